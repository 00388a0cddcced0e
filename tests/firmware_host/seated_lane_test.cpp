// unit::SeatedLane, the unit's extra threads (the simulated job's drawing and model lanes): jobs
// run in order on a thread of their own, seated on the unit's clock; on the charged clock a job's
// computation is that thread's time, delaying no other seated thread; a result stamped at the
// job's end is readable from that time on; drain() waits for every job posted.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "firmware_host/unit/seated_lane.hpp"
#include "sched/simulated_clock.hpp"
#include "tests/sched/sched_fixtures.hpp"

namespace procam::unit {
namespace {

using std::chrono::milliseconds;

TEST(SeatedLane, RunsJobsInOrderOnItsOwnThreadAndDrains) {
  sched::SimulatedClock clock;
  std::vector<int> order;
  std::thread::id lane_thread;
  {
    SeatedLane lane(clock);
    EXPECT_TRUE(lane.idle());
    for (int i = 0; i < 5; ++i)
      lane.post([&, i] {
        order.push_back(i);
        lane_thread = std::this_thread::get_id();
      });
    lane.drain();
    EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
    EXPECT_NE(lane_thread, std::this_thread::get_id());
    EXPECT_EQ(lane.jobsDone(), 5u);
    EXPECT_TRUE(lane.idle());
    lane.post([&] { order.push_back(5); });  // run by the destructor
  }
  EXPECT_EQ(order.size(), 6u);
}

// A lane job computing 8 ms and a thread waking every millisecond: on the charged clock they are
// two cores, so the periodic thread keeps its deadlines, and the job's result becomes readable
// at its end in unit time, not when the host happened to run it.
TEST(SeatedLane, AChargedJobIsItsOwnCoresTimeAndItsResultWaitsForItsEnd) {
  sched::SimulatedClock clock(sched::atNanos(0), {sched::ClockCost::Charged, 1.0, 1.0});
  auto periodic_seat = clock.reserveSeat();
  Stamped<int> result;
  std::vector<sched::Nanos> lateness;
  bool seen_before_end = false, seen_after_end = false;
  {
    SeatedLane lane(clock);
    lane.post([&] {
      sched::test::burnCpu(milliseconds(8));
      result = {42, clock.now()};
    });
    std::thread periodic([&, s = std::move(periodic_seat)]() mutable {
      s->enter();
      for (int i = 1; i <= 20; ++i) {
        const auto deadline = sched::atNanos(i * 1'000'000);
        const auto woke = clock.sleepUntil(deadline);
        lateness.push_back(woke - deadline);
        if (i == 3 && result.readyBy(woke)) seen_before_end = true;
        if (i == 20 && result.readyBy(woke)) seen_after_end = true;
      }
    });
    periodic.join();
    lane.drain();
  }
  for (auto l : lateness) EXPECT_LT(l, milliseconds(1));
  EXPECT_GE(result.ready_at, sched::atNanos(8'000'000));
  EXPECT_FALSE(seen_before_end);  // at 3 ms the 8 ms job had not finished in unit time
  EXPECT_TRUE(seen_after_end);
  EXPECT_EQ(result.value, 42);
}

}  // namespace
}  // namespace procam::unit
