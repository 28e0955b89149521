// PlanMailbox — the single-slot hand-over of the latest LIPM plan from the MPC
// scheduler (one writer: a Python loop in simulation, the MPC thread on the
// robot) to the 1 kHz tick (one reader).
//
// A triple buffer: three preallocated PlanMessage slots; the writer fills its
// own back slot and publishes it by one atomic exchange with the shared
// middle slot; the reader, if something new was published, takes the middle
// slot by one atomic exchange with its front slot. Neither side waits for the
// other (wait-free, no lock), nothing is allocated after construction (the
// slots are sized for the MPC's horizon; a plan of another size is refused),
// and the reader always sees a complete, consistent plan — the newest one
// published before its fetch. Older unread plans are dropped (latest wins).
//
// Threading: post() from one thread at a time, fetch()/latest() from one
// (other) thread at a time. Both are RT-safe.
#pragma once

#include "poise/planning/lipm_mpc.hpp"

#include <array>
#include <atomic>
#include <cstdint>

namespace poise {

struct PlanMessage {
  LipmPlan plan;
  /// The reader's clock [s] at the state the plan was solved from
  /// (WalkingReference::time() of the MpcRequest): sample(t − t_state).
  double t_state{0.0};
  std::uint64_t sequence{0};  ///< 1, 2, … in posting order (0: nothing posted yet)
};

class PlanMailbox {
 public:
  /// Sizes the three slots for plans of `horizon_steps` footsteps (N ≥ 1;
  /// throws std::invalid_argument otherwise). Allocates; not RT-safe.
  explicit PlanMailbox(int horizon_steps);
  PlanMailbox(const PlanMailbox&) = delete;
  PlanMailbox& operator=(const PlanMailbox&) = delete;

  int horizonSteps() const { return horizon_; }

  /// Writer: copies `plan` and publishes it. false (nothing published) if its
  /// sizes differ from horizonSteps(). RT-safe (no allocation, no lock).
  bool post(const LipmPlan& plan, double t_state);

  /// Reader: if a plan was published since the last fetch, makes it the
  /// reader's current message and returns true. RT-safe.
  bool fetch();
  /// Reader: the current message (sequence 0 until the first fetch that found a plan).
  const PlanMessage& latest() const { return slots_[front_]; }

  std::uint64_t posted() const { return posted_.load(std::memory_order_relaxed); }  ///< plans published so far

 private:
  static constexpr unsigned kFresh = 4u;  // bit set in middle_ when it holds an unread plan
  int horizon_{0};
  std::array<PlanMessage, 3> slots_;
  unsigned back_{0};                      // writer-owned
  unsigned front_{1};                     // reader-owned
  std::atomic<unsigned> middle_{2};       // shared: slot index | kFresh
  std::atomic<std::uint64_t> posted_{0};
  std::uint64_t write_sequence_{0};       // writer-owned
};

}  // namespace poise
