#include "poise/emulation/link_faults.hpp"

#include "poise/common/config_error.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace poise {
namespace faults {
namespace {

void checkProbability(double p, const std::string& owner, const char* field) {
  requireConfig(p >= 0.0 && p <= 1.0, owner, field, p, "a probability in [0, 1]");
}

}  // namespace

void LinkFaultRates::validate(const std::string& owner) const {
  checkProbability(loss, owner, "loss");
  checkProbability(corrupt, owner, "corrupt");
  checkProbability(duplicate, owner, "duplicate");
  checkProbability(delay, owner, "delay");
  const double sum = loss + corrupt + duplicate + delay;
  requireConfig(sum <= 1.0 + 1e-12, owner, "loss + corrupt + duplicate + delay", sum,
                "≤ 1 (one fault per unit at most)");
  requireConfig(delay_ticks >= 1 && delay_ticks <= kMaxDelayTicks, owner, "delay_ticks", delay_ticks,
                "1.." + std::to_string(kMaxDelayTicks) + " ticks");
}

const char* to_string(LinkAction a) noexcept {
  switch (a) {
    case LinkAction::kPass: return "pass";
    case LinkAction::kDrop: return "drop";
    case LinkAction::kCorrupt: return "corrupt";
    case LinkAction::kDuplicate: return "duplicate";
    case LinkAction::kDelay: return "delay";
  }
  return "?";
}

LinkFaultInjector::LinkFaultInjector(const LinkFaultRates& rates, std::uint64_t seed, const std::string& owner)
    : rates_(rates), rng_(seed) {
  rates_.validate(owner);
}

LinkAction LinkFaultInjector::next() noexcept {
  ++counters_.units;
  if (!rates_.any()) return LinkAction::kPass;  // no draw: a fault-free link costs nothing
  // 53 random bits → [0, 1); one draw per unit whatever the outcome.
  const double u = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
  double edge = rates_.loss;
  if (u < edge) return ++counters_.dropped, LinkAction::kDrop;
  edge += rates_.corrupt;
  if (u < edge) return ++counters_.corrupted, LinkAction::kCorrupt;
  edge += rates_.duplicate;
  if (u < edge) return ++counters_.duplicated, LinkAction::kDuplicate;
  edge += rates_.delay;
  if (u < edge) return ++counters_.delayed, LinkAction::kDelay;
  return LinkAction::kPass;
}

DelayLine::DelayLine(std::size_t slots, std::size_t max_bytes)
    : storage_(slots * max_bytes), length_(slots, 0), due_(slots, 0), max_bytes_(max_bytes) {}

bool DelayLine::push(const void* data, std::size_t bytes, std::uint64_t due) noexcept {
  if (count_ == length_.size() || bytes > max_bytes_) return false;
  const std::size_t slot = (head_ + count_) % length_.size();
  std::memcpy(storage_.data() + slot * max_bytes_, data, bytes);
  length_[slot] = bytes;
  due_[slot] = due;
  ++count_;
  return true;
}

bool DelayLine::popDue(std::uint64_t now, void* out, std::size_t& bytes) noexcept {
  if (count_ == 0 || due_[head_] > now) return false;
  bytes = length_[head_];
  std::memcpy(out, storage_.data() + head_ * max_bytes_, bytes);
  head_ = (head_ + 1) % length_.size();
  --count_;
  return true;
}

}  // namespace faults
}  // namespace poise
