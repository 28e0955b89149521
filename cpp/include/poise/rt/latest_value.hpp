// LatestValue<T> — a wait-free single-writer / single-reader hand-over of the
// newest value of a small copyable T between two threads (the 1 kHz tick and
// the MPC thread): a triple buffer, like PlanMailbox. The writer fills its
// back slot and swaps it with the shared middle slot (one atomic exchange);
// the reader, if something new was published, swaps the middle slot with its
// front slot. Neither waits for the other; older unread values are dropped
// (latest wins); the reader always sees a complete value.
//
// Threading: publish() from one thread, fetch()/value() from one other thread.
// RT-safe (no allocation, no lock) if copying T is.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>

namespace poise {
namespace rt {

template <class T>
class LatestValue {
 public:
  LatestValue() = default;
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  /// Writer: publishes a copy of `value`. RT-safe.
  void publish(const T& value) noexcept {
    slots_[back_].value = value;
    slots_[back_].sequence = ++write_sequence_;
    back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex;
  }
  /// Reader: true if a value was published since the last fetch (it is then value()). RT-safe.
  bool fetch() noexcept {
    if (!(middle_.load(std::memory_order_relaxed) & kFresh)) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }
  /// Reader: the value of the last successful fetch (T{} before the first).
  const T& value() const noexcept { return slots_[front_].value; }
  /// Reader: its publication number (1, 2, …; 0 before the first fetch that found one).
  std::uint64_t sequence() const noexcept { return slots_[front_].sequence; }

 private:
  static constexpr unsigned kFresh = 4u, kIndex = 3u;
  struct Slot {
    T value{};
    std::uint64_t sequence{0};
  };
  std::array<Slot, 3> slots_{};
  unsigned back_{0};                 // writer-owned
  unsigned front_{1};                // reader-owned
  std::atomic<unsigned> middle_{2};  // shared: slot index | kFresh
  std::uint64_t write_sequence_{0};  // writer-owned
};

}  // namespace rt
}  // namespace poise
