// A real DLPC350 (LightCrafter 4500) on USB: read the version, program a display plan, start it,
// read the status back and check it, stop it and check again. Whether a controller is attached
// is read from sysfs (no libusb, no permission needed): only its absence skips (exit 77). With
// one attached, libusb failing to start, to list it or to open it is a failure, as is any status
// but the one a programmed, started (then stopped) controller gives.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "drivers/dlpc350.hpp"
#include "drivers/libusb_transport.hpp"
#include "sched/monotonic_clock.hpp"
#include "sched/plan_builder.hpp"
#include "tests/drivers/dlpc350_test_plans.hpp"
#include "tests/firmware_host/procamd_hardware_devices.hpp"

namespace procam::drivers {
namespace {

// Status bits as DLPU010 ("Read Hardware / System / Main Status") numbers them; like the
// driver's reading of the main status, unconfirmed on a controller until this test runs.
constexpr std::uint8_t kHwInitDone = 0x01;
// Incompatible controller or DMD, DMD reset controller error, forced swap error, sequencer
// abort, sequencer error.
constexpr std::uint8_t kHwErrors = 0x02 | 0x04 | 0x08 | 0x40 | 0x80;
constexpr std::uint8_t kSysMemoryTestPassed = 0x01;

// The status once the sequencer has reached `running`: the controller acts on a sequence
// command at its next frame, so a read straight after the command may still see the old state.
// Waits up to 1 s (60 frames): a bound on waiting, not a figure under test.
Result<ProjectorStatus> statusOnce(Dlpc350& dlp, bool running) {
  Result<ProjectorStatus> st = dlp.status();
  for (int i = 0; i < 100 && st && st->running != running; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    st = dlp.status();
  }
  return st;
}

void expectHealthy(const ProjectorStatus& st, const char* when) {
  EXPECT_NE(st.hardware & kHwInitDone, 0) << when << ": " << st.text;
  EXPECT_EQ(st.hardware & kHwErrors, 0) << when << ": error bits set: " << st.text;
  EXPECT_NE(st.system & kSysMemoryTestPassed, 0) << when << ": " << st.text;
}

TEST(Dlpc350Hardware, ProgramStartAndReadTheStatusBack) {
  if (!test::usbDevicePresent("0451", "6401"))
    GTEST_SKIP() << "no DLPC350 (0451:6401) in /sys/bus/usb/devices";
  UsbDeviceId id{
      dlpc350::kVendorId, dlpc350::kProductId, {}, dlpc350::kEndpointOut, dlpc350::kEndpointIn, 0,
      "DLPC350"};
  auto transport = LibusbTransport::create(id);
  ASSERT_TRUE(transport) << "a DLPC350 is attached: " << transport.error().message;
  auto found = (*transport)->list();
  ASSERT_TRUE(found) << found.error().message;
  ASSERT_FALSE(found->empty()) << "sysfs lists a DLPC350 (0451:6401), libusb finds none";
  for (const auto& d : *found)
    EXPECT_TRUE(d.problem.empty()) << "bus " << d.bus << " port " << d.port << ": " << d.problem;
  sched::MonotonicClock clock;
  Dlpc350 dlp(std::move(*transport), clock);
  auto v = dlp.version();
  ASSERT_TRUE(v.has_value()) << v.error().message;
  // An all-zero version is a reply of nothing: every released firmware has an application one.
  EXPECT_NE(v->application, 0u) << v->text();
  std::printf("%s: %s\n", dlp.describe().c_str(), v->text().c_str());
  sched::PlanRequest r;
  r.kind = sched::PlanKind::DisplayOnly;
  auto plan = sched::buildPlan(r, testing::oneProjectorOneCamera());
  ASSERT_TRUE(plan.has_value()) << plan.error();
  // programPlan stops the sequencer, programs, validates (a rejected sequence is an error
  // carrying the controller's validation byte) and leaves it stopped.
  auto p = dlp.programPlan(*plan, 0, SequenceTiming{});
  ASSERT_TRUE(p.has_value()) << p.error().message;
  auto programmed = dlp.status();
  ASSERT_TRUE(programmed.has_value()) << programmed.error().message;
  expectHealthy(*programmed, "programmed");
  EXPECT_FALSE(programmed->running) << "programmed, not started: " << programmed->text;

  auto started = dlp.start();
  ASSERT_TRUE(started.has_value()) << started.error().message;
  auto running = statusOnce(dlp, true);
  ASSERT_TRUE(running.has_value()) << running.error().message;
  std::printf("started: %s\n", running->text.c_str());
  expectHealthy(*running, "started");
  EXPECT_TRUE(running->running) << "started: " << running->text;

  auto stopped_cmd = dlp.stop();
  ASSERT_TRUE(stopped_cmd.has_value()) << stopped_cmd.error().message;
  auto stopped = statusOnce(dlp, false);
  ASSERT_TRUE(stopped.has_value()) << stopped.error().message;
  std::printf("stopped: %s\n", stopped->text.c_str());
  expectHealthy(*stopped, "stopped");
  EXPECT_FALSE(stopped->running) << "stopped: " << stopped->text;
  // The connection held for every command (replies flushed on opening may be an earlier
  // process's, so they are not counted against this run).
  EXPECT_EQ(dlp.counters().reconnects, 0u);
}

}  // namespace
}  // namespace procam::drivers
