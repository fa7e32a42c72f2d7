#pragma once
/// Lock-free hand-over between the link thread and the loop thread, allocation-free.
/// Seqlock<T>: one writer, any readers, latest value wins (T trivially copyable; words are atomics, so a
/// torn read is a retry, never a data race). SpscQueue<T, N>: one producer, one consumer, bounded; a full
/// queue refuses the push (counted by the caller).
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace firmware::link {

template <class T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>);
  static constexpr std::size_t kWords = (sizeof(T) + 7) / 8;

 public:
  void write(const T& v) noexcept {
    std::array<uint64_t, kWords> w{};
    std::memcpy(w.data(), &v, sizeof(T));
    const uint32_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(w[i], std::memory_order_release);
    seq_.store(s + 2, std::memory_order_release);
    count_.fetch_add(1, std::memory_order_release);
  }
  /// False before the first write, or when every retry met a concurrent write (keep the previous copy).
  bool read(T& out) const noexcept {
    if (count_.load(std::memory_order_acquire) == 0) return false;
    for (int attempt = 0; attempt < 8; ++attempt) {
      const uint32_t s1 = seq_.load(std::memory_order_acquire);
      if (s1 & 1u) continue;
      std::array<uint64_t, kWords> w{};
      for (std::size_t i = 0; i < kWords; ++i) w[i] = words_[i].load(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s1) {
        std::memcpy(static_cast<void*>(&out), w.data(), sizeof(T));  // T is trivially copyable
        return true;
      }
    }
    return false;
  }
  [[nodiscard]] uint64_t count() const noexcept { return count_.load(std::memory_order_acquire); }

 private:
  std::atomic<uint32_t> seq_{0};
  std::array<std::atomic<uint64_t>, kWords> words_{};
  std::atomic<uint64_t> count_{0};
};

template <class T, std::size_t N>
class SpscQueue {
  static_assert(std::is_trivially_copyable_v<T>);
  static_assert((N & (N - 1)) == 0, "N must be a power of two");

 public:
  bool push(const T& v) noexcept {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) == N) return false;
    buf_[h & (N - 1)] = v;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  bool pop(T& out) noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return false;
    out = buf_[t & (N - 1)];
    tail_.store(t + 1, std::memory_order_release);
    return true;
  }

 private:
  std::array<T, N> buf_{};
  std::atomic<std::size_t> head_{0}, tail_{0};
};

}  // namespace firmware::link
