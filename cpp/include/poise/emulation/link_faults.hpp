// Link faults — deterministic, seeded decisions of what happens to each unit
// crossing one direction of a bus link (a CAN frame or CAN-over-UDP datagram,
// an EtherCAT frame; each adapter says which): passed, lost, corrupted,
// duplicated or delayed by N ticks. Used by the virtual robot to emulate a bad
// cable; the decisions depend only on the seed and the number of units seen,
// so a lockstep run with faults is reproducible.
//
// Model / Data: LinkFaultRates is the configuration (validated once); the
// injector and the DelayLine are per-link workspaces sized at construction.
// Everything except the constructors and validate() is RT-safe: no
// allocation, no exception.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace poise {
namespace faults {

/// Fault probabilities of one link direction, per unit, each in [0, 1] and
/// summing to ≤ 1 (one uniform draw per unit picks at most one fault).
struct LinkFaultRates {
  static constexpr int kMaxDelayTicks = 16;

  double loss{0.0};       ///< the unit disappears
  double corrupt{0.0};    ///< the unit arrives malformed at our protocol layer (the receiver rejects and counts it)
  double duplicate{0.0};  ///< the unit arrives twice
  double delay{0.0};      ///< the unit arrives delay_ticks ticks late
  int delay_ticks{1};     ///< [ticks] (physics steps), 1..kMaxDelayTicks

  /// Throws std::invalid_argument "<owner>.loss (= 1.5): expected a probability in [0, 1]",
  /// and for a sum above 1 or delay_ticks out of range. Not RT-safe.
  void validate(const std::string& owner) const;
  bool any() const noexcept { return loss > 0.0 || corrupt > 0.0 || duplicate > 0.0 || delay > 0.0; }
};

enum class LinkAction : std::uint8_t { kPass = 0, kDrop, kCorrupt, kDuplicate, kDelay };
const char* to_string(LinkAction a) noexcept;

/// What one direction did (monotonic since construction).
struct LinkFaultCounters {
  std::uint64_t units{0};       ///< units decided on
  std::uint64_t dropped{0};
  std::uint64_t corrupted{0};
  std::uint64_t duplicated{0};
  std::uint64_t delayed{0};
  std::uint64_t delay_overflow{0};  ///< delayed units dropped because the delay line was full
  std::uint64_t injected() const noexcept { return dropped + corrupted + duplicated + delayed; }
};

/// One direction's decisions: exactly one uniform draw from
/// std::mt19937_64(seed) per unit.
class LinkFaultInjector {
 public:
  /// Validates `rates` (owner names them in messages). Not RT-safe.
  LinkFaultInjector(const LinkFaultRates& rates, std::uint64_t seed, const std::string& owner);

  /// The fate of the next unit, counted (kDelay: the caller stores the unit
  /// and calls countDelayOverflow() if it cannot). RT-safe.
  LinkAction next() noexcept;
  void countDelayOverflow() noexcept { ++counters_.delay_overflow; }

  const LinkFaultRates& rates() const noexcept { return rates_; }
  const LinkFaultCounters& counters() const noexcept { return counters_; }

 private:
  LinkFaultRates rates_;
  std::mt19937_64 rng_;
  LinkFaultCounters counters_;
};

/// Fixed-capacity store of delayed units (up to `max_bytes` bytes each),
/// released in arrival order once their due tick has come.
class DelayLine {
 public:
  /// `slots` units of at most `max_bytes` bytes, allocated here. Not RT-safe.
  DelayLine(std::size_t slots, std::size_t max_bytes);

  /// Stores a copy of `bytes` bytes due at tick `due`; false if full or too big. RT-safe.
  bool push(const void* data, std::size_t bytes, std::uint64_t due) noexcept;
  /// Copies the oldest unit due at or before `now` into `out` (≥ max_bytes
  /// of room) and removes it; false if none is due. RT-safe.
  bool popDue(std::uint64_t now, void* out, std::size_t& bytes) noexcept;
  std::size_t size() const noexcept { return count_; }
  std::size_t maxBytes() const noexcept { return max_bytes_; }

 private:
  std::vector<std::uint8_t> storage_;
  std::vector<std::size_t> length_;
  std::vector<std::uint64_t> due_;
  std::size_t max_bytes_, head_{0}, count_{0};
};

}  // namespace faults
}  // namespace poise
