// The real DLPC350 driver against the simulated controller, which parses the same USB reports:
// the whole programming sequence in the working order, and every fault surfacing as a named
// error from which the next attempt recovers.
#include <gtest/gtest.h>

#include <memory>

#include "drivers/dlpc350.hpp"
#include "hw/sim/sim_dlpc350.hpp"
#include "sched/simulated_clock.hpp"
#include "tests/drivers/dlpc350_test_plans.hpp"

namespace procam::drivers {
namespace {

using hw::sim::SimDlpc350;
using hw::sim::SimSequenceState;

// The working order of FACTS.md, as command codes; the mailbox-data write is one message.
const std::vector<std::uint16_t> kProgramOrder = {
    0x1A24,  // stop
    0x1A1B,  // display mode: pattern
    0x1A22,  // pattern source: video port
    0x1A31,  // LUT configuration
    0x1A23,  // trigger mode: VSYNC
    0x1A29,  // exposure and period
    0x1A1D,  // TRIG_OUT_1
    0x1A1E,  // TRIG_OUT_2
    0x1A33,  // open mailbox 2
    0x1A32,  // address 0
    0x1A34,  // entries
    0x1A33,  // close
    0x1A1A,  // validate (write), then reads polling it
};

class Dlpc350Sim : public ::testing::Test {
 protected:
  Dlpc350Sim() : sim(clock), dlp(sim.port(), clock) {}

  std::vector<std::uint16_t> writes() const {
    std::vector<std::uint16_t> w;
    for (const auto& c : sim.log())
      if (!c.read) w.push_back(c.code);
    return w;
  }

  sched::SimulatedClock clock;
  SimDlpc350 sim;
  Dlpc350 dlp;
  sched::SlotPlan plan = testing::hiddenPlan();
};

TEST_F(Dlpc350Sim, ProgramsPlanInWorkingOrderAndStarts) {
  const sched::TimePoint t0 = clock.now();
  auto r = dlp.programPlan(plan, 0, SequenceTiming{});
  ASSERT_TRUE(r.has_value()) << r.error().message;
  EXPECT_EQ(writes(), kProgramOrder);
  // Validation took the controller's 30 ms, polled every 10 ms on the simulated clock.
  EXPECT_GE(clock.now() - t0, sched::Nanos(30'000'000));
  EXPECT_GE(dlp.counters().validation_polls, 3u);
  for (const auto& c : sim.log()) EXPECT_FALSE(c.nacked) << c.why;
  // 24 entries = 72 bytes went as one message in two reports.
  const auto lut = sim.lut();
  ASSERT_EQ(lut.size(), 24u);
  for (int k = 0; k < 24; ++k) {
    const auto& e = lut[static_cast<std::size_t>(k)];
    EXPECT_EQ(e.pattern, k);
    EXPECT_EQ(e.bit_depth, 1);
    EXPECT_EQ(e.trigger, k == 0 ? 0 : 3);
    EXPECT_EQ(e.leds, (k == 6 || k == 7) ? 7 : 2) << "slot " << k;
  }
  EXPECT_EQ(sim.exposureUs(), 694u);
  EXPECT_EQ(sim.periodUs(), 694u);
  EXPECT_EQ(sim.displayMode(), 1);
  EXPECT_EQ(sim.triggerMode(), 0);
  EXPECT_EQ(sim.state(), SimSequenceState::Stopped);

  ASSERT_TRUE(dlp.start().has_value());
  EXPECT_EQ(sim.state(), SimSequenceState::Running);
  auto st = dlp.status();
  ASSERT_TRUE(st.has_value()) << st.error().message;
  EXPECT_TRUE(st->running) << st->text;
  ASSERT_TRUE(dlp.stop().has_value());
  EXPECT_EQ(sim.state(), SimSequenceState::Stopped);
}

TEST_F(Dlpc350Sim, MailboxDataIsChunked) {
  const int before = sim.reportsReceived();
  ASSERT_TRUE(dlp.programPlan(plan, 0, SequenceTiming{}).has_value());
  // 12 single-report writes, the two-report mailbox data, and the validation reads.
  const int reads = static_cast<int>(dlp.counters().validation_polls);
  EXPECT_EQ(sim.reportsReceived() - before, 12 + 2 + reads);
}

TEST_F(Dlpc350Sim, VersionLedsAndReadback) {
  auto v = dlp.firmwareVersion();
  ASSERT_TRUE(v.has_value()) << v.error().message;
  EXPECT_EQ(*v, "application 3.0.0, API 2.0.0, software config 0.1.0, sequencer config 0.1.0");
  ASSERT_TRUE(dlp.setLedCurrents(LedCurrents{10, 20, 30}).has_value());
  EXPECT_EQ(sim.ledCurrents(), (std::array<std::uint8_t, 3>{10, 20, 30}));
  auto ep = dlp.read(dlpc350::kExposurePeriod, 8);
  ASSERT_TRUE(ep.has_value());
  EXPECT_EQ(*ep, std::vector<std::uint8_t>(8, 0));  // power-on values
}

TEST_F(Dlpc350Sim, SettingsWhileRunningAreRefusedByTheController) {
  ASSERT_TRUE(dlp.programPlan(plan, 0, SequenceTiming{}).has_value());
  ASSERT_TRUE(dlp.start().has_value());
  std::vector<std::uint8_t> ep(8, 0);
  auto r = dlp.write(dlpc350::kExposurePeriod, ep);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::Nack);
  EXPECT_NE(r.error().message.find("'exposure and frame period' (1A 29)"), std::string::npos)
      << r.error().message;
  // programPlan stops first, so it works while running.
  EXPECT_TRUE(dlp.programPlan(plan, 0, SequenceTiming{}).has_value());
}

TEST_F(Dlpc350Sim, InjectedNackNamesTheCommandAndNextAttemptRecovers) {
  sim.nackNext(0x1A34);
  auto r = dlp.programPlan(plan, 0, SequenceTiming{});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::Nack);
  EXPECT_NE(r.error().message.find("mailbox data"), std::string::npos) << r.error().message;
  // The driver closed the mailbox after the refusal.
  EXPECT_EQ(writes().back(), 0x1A33);
  EXPECT_EQ(sim.log().back().params, std::vector<std::uint8_t>{0});
  auto again = dlp.programPlan(plan, 0, SequenceTiming{});
  EXPECT_TRUE(again.has_value()) << again.error().message;
  EXPECT_TRUE(dlp.start().has_value());
}

TEST_F(Dlpc350Sim, ReplyTimeoutThenRecovery) {
  sim.dropReplies(1);
  auto r = dlp.programPlan(plan, 0, SequenceTiming{});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::Timeout);
  EXPECT_NE(r.error().message.find("no reply within 200 ms"), std::string::npos)
      << r.error().message;
  EXPECT_TRUE(dlp.programPlan(plan, 0, SequenceTiming{}).has_value());
}

TEST_F(Dlpc350Sim, LateReplyIsFlushedBeforeTheNextCommand) {
  sim.lateReplies(1);
  auto r = dlp.stop();
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::Timeout);
  // The late reply is now waiting; without the flush the next command would read it.
  auto again = dlp.programPlan(plan, 0, SequenceTiming{});
  EXPECT_TRUE(again.has_value()) << again.error().message;
  EXPECT_EQ(dlp.counters().flushed_replies, 1u);
}

TEST_F(Dlpc350Sim, WrongSequenceEchoIsNamed) {
  sim.corruptEcho(1);
  auto r = dlp.programPlan(plan, 0, SequenceTiming{});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::SequenceMismatch);
  EXPECT_NE(r.error().message.find("echoed sequence"), std::string::npos) << r.error().message;
  EXPECT_TRUE(dlp.programPlan(plan, 0, SequenceTiming{}).has_value());
}

TEST_F(Dlpc350Sim, ValidationFailureBitsBecomeNamedErrors) {
  SequenceTiming t;
  t.plane_exposure = sched::Nanos(600'000);  // 694 - 600 = 94 us dark gap, under 230 us
  auto r = dlp.programPlan(plan, 0, t);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::ValidationFailed);
  EXPECT_EQ(r.error().detail, dlpc350::kValidDarkGapTooShort);
  EXPECT_NE(r.error().message.find("period minus exposure under 230 us"), std::string::npos)
      << r.error().message;
  // The controller refuses to start an invalid sequence.
  auto s = dlp.start();
  ASSERT_FALSE(s.has_value());
  EXPECT_EQ(s.error().code, ErrorCode::Nack);
  EXPECT_NE(sim.log().back().why.find("without a passed validation"), std::string::npos);

  t.plane_exposure = sched::Nanos(100'000);  // under the 1-bit minimum exposure
  r = dlp.programPlan(plan, 0, t);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().detail & dlpc350::kValidBadExposurePeriod, dlpc350::kValidBadExposurePeriod);
  EXPECT_NE(r.error().message.find("exposure or period out of range"), std::string::npos);

  t.plane_exposure = sched::Nanos(400'000);  // 294 us gap: fine
  EXPECT_TRUE(dlp.programPlan(plan, 0, t).has_value());
  EXPECT_TRUE(dlp.start().has_value());
}

TEST_F(Dlpc350Sim, PeriodsOverrunningTheVideoFrameFailValidation) {
  SequenceTiming t;
  t.frame_period = sched::Nanos(20'000'000);  // 833 us slots: 24 of them overrun 16.7 ms
  auto r = dlp.programPlan(plan, 0, t);
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::ValidationFailed);
  EXPECT_EQ(r.error().detail, dlpc350::kValidBadExposurePeriod);
}

TEST(Dlpc350SimBusy, ValidationThatNeverEndsTimesOut) {
  sched::SimulatedClock clock;
  hw::sim::SimDlpc350Config cfg;
  cfg.validation_time = sched::Nanos(10'000'000'000);
  SimDlpc350 sim(clock, cfg);
  Dlpc350 dlp(sim.port(), clock);
  const sched::TimePoint t0 = clock.now();
  auto r = dlp.programPlan(testing::hiddenPlan(), 0, SequenceTiming{});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::ValidationBusy);
  EXPECT_NE(r.error().message.find("after 2000 ms"), std::string::npos) << r.error().message;
  const auto waited = clock.now() - t0;
  EXPECT_GE(waited, sched::Nanos(2'000'000'000));
  EXPECT_LT(waited, sched::Nanos(2'100'000'000));
}

TEST_F(Dlpc350Sim, UnplugMidSequenceThenReconnect) {
  ASSERT_TRUE(dlp.programPlan(plan, 0, SequenceTiming{}).has_value());
  sim.clearLog();
  sim.unplugAfterReports(5);  // the 6th report (exposure and period) is lost
  auto r = dlp.programPlan(plan, 0, SequenceTiming{});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::Disconnected);
  EXPECT_NE(r.error().message.find("exposure and frame period"), std::string::npos)
      << r.error().message;
  // Still unplugged: a clear error at once, nothing hangs.
  auto absent = dlp.programPlan(plan, 0, SequenceTiming{});
  ASSERT_FALSE(absent.has_value());
  EXPECT_EQ(absent.error().code, ErrorCode::NotFound);
  // Plugged in again (the controller restarted): the driver reopens and programs from scratch.
  sim.replug(/*power_cycle=*/true);
  sim.clearLog();
  auto ok = dlp.programPlan(plan, 0, SequenceTiming{});
  ASSERT_TRUE(ok.has_value()) << ok.error().message;
  EXPECT_EQ(writes(), kProgramOrder);
  EXPECT_EQ(dlp.counters().reconnects, 1u);
  EXPECT_EQ(sim.lut().size(), 24u);
  EXPECT_TRUE(dlp.start().has_value());
}

TEST_F(Dlpc350Sim, PlanThatCannotBeExpressedSendsNothing) {
  sched::SlotPlan bad = plan;
  bad.frames[5].projectors[0][3].leds = sched::kLedBlue;
  auto r = dlp.programPlan(bad, 0, SequenceTiming{});
  ASSERT_FALSE(r.has_value());
  EXPECT_EQ(r.error().code, ErrorCode::InvalidArgument);
  EXPECT_TRUE(sim.log().empty());
}

TEST_F(Dlpc350Sim, MultiFrameSequenceValidates) {
  sched::SlotPlan two = plan;
  two.frames.resize(2);
  two.frames[1].projectors[0][3] = sched::Slot{sched::SlotRole::Display, sched::kLedRed, 0};
  auto r = dlp.programPlan(two, 0, SequenceTiming{});
  ASSERT_TRUE(r.has_value()) << r.error().message;
  const auto lut = sim.lut();
  ASSERT_EQ(lut.size(), 48u);
  EXPECT_EQ(lut[27].leds, sched::kLedRed);
  EXPECT_EQ(lut[24].trigger, 0);
}

}  // namespace
}  // namespace procam::drivers
