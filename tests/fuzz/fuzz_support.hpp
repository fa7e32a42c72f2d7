#pragma once
// Shared by the libFuzzer targets: a broken invariant is reported like a crash (libFuzzer saves the input).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>

namespace rov_fuzz {

[[noreturn]] inline void finding(std::string_view what) {
  std::fprintf(stderr, "FUZZ FINDING: %.*s\n", static_cast<int>(what.size()), what.data());
  std::abort();
}

inline void require(bool ok, std::string_view what) {
  if (!ok) finding(what);
}

}  // namespace rov_fuzz
