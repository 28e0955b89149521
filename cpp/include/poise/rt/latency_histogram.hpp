// LatencyHistogram — a fixed-bin histogram of durations for the real-time
// loop (per-tick compute time, wake-up latency): preallocated at construction,
// add() is RT-safe (no allocation, no lock, O(1)); percentiles are read after
// the run (or from another thread once the loop has stopped).
#pragma once

#include <cstdint>
#include <vector>

namespace poise {
namespace rt {

class LatencyHistogram {
 public:
  /// Bins of `bin_ns` [ns] from 0 to max_ns; larger samples go to an overflow
  /// bin (their maximum is still exact). Throws std::invalid_argument on
  /// bin_ns ≤ 0 or max_ns < bin_ns. Not RT-safe.
  explicit LatencyHistogram(std::int64_t bin_ns = 1000, std::int64_t max_ns = 20'000'000);

  /// Records one sample [ns]; negative samples count as 0. RT-safe.
  void add(std::int64_t ns) noexcept;
  void clear() noexcept;

  std::uint64_t count() const noexcept { return count_; }
  std::int64_t maxNs() const noexcept { return max_ns_seen_; }
  double meanNs() const noexcept { return count_ ? static_cast<double>(sum_ns_) / static_cast<double>(count_) : 0.0; }
  /// The q-quantile (q in [0, 1]) [ns], to the bin's upper edge (the exact
  /// maximum for the last sample or the overflow bin); 0 without samples.
  double quantileNs(double q) const noexcept;
  std::uint64_t overflow() const noexcept { return bins_.back(); }

 private:
  std::int64_t bin_ns_;
  std::vector<std::uint64_t> bins_;  // last = overflow
  std::uint64_t count_{0};
  std::int64_t sum_ns_{0};
  std::int64_t max_ns_seen_{0};
};

}  // namespace rt
}  // namespace poise
