// PlanMailbox: latest plan wins, nothing before the first post, wrong-sized
// plans refused, a concurrent writer never tears a plan the reader holds,
// and post/fetch allocate nothing.
#define BOOST_TEST_MODULE plan_mailbox
#include <boost/test/unit_test.hpp>

#include <atomic>
#include <stdexcept>
#include <thread>

#include "poise/control/walking/plan_mailbox.hpp"
#include "support/allocation_counter.hpp"

using namespace poise;

namespace {

LipmPlan planOf(int n, double value) {
  LipmPlan p;
  p.status = LipmMpcStatus::kSolved;
  p.footsteps_world.setConstant(n, 2, value);
  p.nominal_world.setConstant(n, 2, value);
  p.footstep_yaw.setConstant(n, value);
  p.footstep_side.setConstant(n, 1);
  p.com_position_world.setConstant(n + 1, 2, value);
  p.com_velocity_world.setConstant(n + 1, 2, value);
  p.time_remaining = value;
  return p;
}

// Every field of a plan made by planOf(·, v) equals v.
bool consistent(const PlanMessage& m) {
  const double v = m.t_state;
  const LipmPlan& p = m.plan;
  return (p.footsteps_world.array() == v).all() && (p.nominal_world.array() == v).all() &&
         (p.footstep_yaw.array() == v).all() && (p.com_position_world.array() == v).all() &&
         (p.com_velocity_world.array() == v).all() && p.time_remaining == v;
}

}  // namespace

BOOST_AUTO_TEST_CASE(latest_plan_wins) {
  PlanMailbox box(10);
  BOOST_TEST(!box.fetch());
  BOOST_TEST(box.latest().sequence == 0u);
  BOOST_TEST(box.post(planOf(10, 1.0), 1.0));
  BOOST_TEST(box.post(planOf(10, 2.0), 2.0));
  BOOST_TEST(box.fetch());
  BOOST_TEST(box.latest().sequence == 2u);
  BOOST_TEST(box.latest().t_state == 2.0);
  BOOST_TEST(consistent(box.latest()));
  BOOST_TEST(!box.fetch());  // nothing new: the current message stays
  BOOST_TEST(box.latest().t_state == 2.0);
  BOOST_TEST(box.post(planOf(10, 3.0), 3.0));
  BOOST_TEST(box.fetch());
  BOOST_TEST(box.latest().t_state == 3.0);
  BOOST_TEST(box.posted() == 3u);
}

BOOST_AUTO_TEST_CASE(wrong_size_is_refused) {
  PlanMailbox box(10);
  BOOST_TEST(!box.post(planOf(9, 1.0), 1.0));
  BOOST_TEST(!box.fetch());
  BOOST_TEST(box.posted() == 0u);
  BOOST_CHECK_THROW(PlanMailbox(0), std::invalid_argument);
}

BOOST_AUTO_TEST_CASE(post_and_fetch_allocate_nothing) {
  PlanMailbox box(10);
  const LipmPlan p = planOf(10, 4.0);
  const long before = test::heapAllocations();
  for (int i = 0; i < 100; ++i) {
    box.post(p, 4.0);
    box.fetch();
  }
  BOOST_TEST(test::heapAllocations() == before);
  BOOST_TEST(consistent(box.latest()));
}

BOOST_AUTO_TEST_CASE(concurrent_writer_never_tears_a_plan) {
  PlanMailbox box(10);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    LipmPlan p = planOf(10, 0.0);
    for (int i = 1; i <= 20000; ++i) {
      const double v = i;
      p.footsteps_world.setConstant(v);
      p.nominal_world.setConstant(v);
      p.footstep_yaw.setConstant(v);
      p.com_position_world.setConstant(v);
      p.com_velocity_world.setConstant(v);
      p.time_remaining = v;
      box.post(p, v);
    }
    done = true;
  });
  std::uint64_t last = 0;
  long fetched = 0, torn = 0, backwards = 0;
  for (;;) {
    const bool finished = done.load();  // read before the fetch: a post before `done` is still seen
    if (!box.fetch()) {
      if (finished) break;
      continue;
    }
    ++fetched;
    const PlanMessage& m = box.latest();
    if (!consistent(m)) ++torn;
    if (m.sequence <= last) ++backwards;
    last = m.sequence;
  }
  writer.join();
  BOOST_TEST(torn == 0);
  BOOST_TEST(backwards == 0);
  BOOST_TEST(fetched > 0);
  BOOST_TEST(box.latest().sequence == 20000u);  // the last post is never lost
  BOOST_TEST(consistent(box.latest()));
}
