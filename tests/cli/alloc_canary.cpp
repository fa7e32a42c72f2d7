// Deliberately violates the loop-path rules (heap + throw) so that cli.no_alloc_symbols.canary proves the
// symbol check detects both. Never linked into anything.
#include <stdexcept>

namespace rov_canary {

int* make_on_heap(int v) {
  return new int(v);
}

int checked(int v) {
  if (v < 0) throw std::invalid_argument("negative");
  return v;
}

}  // namespace rov_canary
