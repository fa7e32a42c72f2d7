// toml++'s compiled part: with TOML_HEADER_ONLY=0 (rov_deps) its parser and printers are compiled here, once,
// instead of in every unit that includes tomlpp.hpp (3.7 s of CPU per unit under GCC -O2, 6 s under clang
// ASan+UBSan). Included through tomlpp.hpp so that the parser is built with the same assertion settings.
#define TOML_IMPLEMENTATION
#include "firmware/configio/tomlpp.hpp"
