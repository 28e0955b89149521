#include "poise/rt/latency_histogram.hpp"

#include "poise/common/config_error.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace poise {
namespace rt {

LatencyHistogram::LatencyHistogram(std::int64_t bin_ns, std::int64_t max_ns) : bin_ns_(bin_ns) {
  requireConfig(bin_ns > 0, "LatencyHistogram", "bin_ns", bin_ns, "> 0 ns");
  if (max_ns < bin_ns)
    throwConfigError("LatencyHistogram", "max_ns", configValueText(max_ns), "≥ bin_ns");
  bins_.assign(static_cast<std::size_t>(max_ns / bin_ns) + 1, 0);
}

void LatencyHistogram::add(std::int64_t ns) noexcept {
  ns = std::max<std::int64_t>(ns, 0);
  const std::size_t bin = std::min<std::size_t>(static_cast<std::size_t>(ns / bin_ns_), bins_.size() - 1);
  ++bins_[bin];
  ++count_;
  sum_ns_ += ns;
  max_ns_seen_ = std::max(max_ns_seen_, ns);
}

void LatencyHistogram::clear() noexcept {
  std::fill(bins_.begin(), bins_.end(), 0);
  count_ = 0;
  sum_ns_ = 0;
  max_ns_seen_ = 0;
}

double LatencyHistogram::quantileNs(double q) const noexcept {
  if (count_ == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  // rank of the sample (1-based), nearest-rank definition
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen >= rank) {
      if (i + 1 == bins_.size() || seen == count_) return static_cast<double>(max_ns_seen_);
      return static_cast<double>(std::min<std::int64_t>(static_cast<std::int64_t>(i + 1) * bin_ns_, max_ns_seen_));
    }
  }
  return static_cast<double>(max_ns_seen_);
}

}  // namespace rt
}  // namespace poise
