#pragma once
/// Counts heap allocations (operator new and malloc family) made by the calling thread while counting is on.
/// The replacement operators live in alloc_counter.cpp; a binary that calls any function below links them in.
/// Under AddressSanitizer only operator new is counted (ASan owns malloc).
#include <cstdint>

namespace firmware::alloc {

void set_counting(bool on) noexcept;
[[nodiscard]] bool counting() noexcept;
[[nodiscard]] uint64_t count() noexcept;
void reset() noexcept;

/// RAII: counts allocations in its scope.
class CountingScope {
 public:
  CountingScope() noexcept { set_counting(true); }
  ~CountingScope() { set_counting(false); }
  CountingScope(const CountingScope&) = delete;
  CountingScope& operator=(const CountingScope&) = delete;
};

}  // namespace firmware::alloc
