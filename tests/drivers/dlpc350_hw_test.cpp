// A real DLPC350 (LightCrafter 4500) on USB: read the version, program a display plan, start it
// and read the status back. Skips (exit 77) when no controller is attached.
#include <gtest/gtest.h>

#include "drivers/dlpc350.hpp"
#include "drivers/libusb_transport.hpp"
#include "sched/monotonic_clock.hpp"
#include "sched/plan_builder.hpp"
#include "tests/drivers/dlpc350_test_plans.hpp"

namespace procam::drivers {
namespace {

TEST(Dlpc350Hardware, ProgramAndStartASequence) {
  UsbDeviceId id{
      dlpc350::kVendorId, dlpc350::kProductId, {}, dlpc350::kEndpointOut, dlpc350::kEndpointIn, 0,
      "DLPC350"};
  auto transport = LibusbTransport::create(id);
  if (!transport) GTEST_SKIP() << transport.error().message;
  auto found = (*transport)->list();
  if (!found || found->empty()) GTEST_SKIP() << "no DLPC350 (0451:6401) attached";
  sched::MonotonicClock clock;
  Dlpc350 dlp(std::move(*transport), clock);
  auto v = dlp.firmwareVersion();
  ASSERT_TRUE(v.has_value()) << v.error().message;
  std::printf("%s: %s\n", dlp.describe().c_str(), v->c_str());
  sched::PlanRequest r;
  r.kind = sched::PlanKind::DisplayOnly;
  auto plan = sched::buildPlan(r, testing::oneProjectorOneCamera());
  ASSERT_TRUE(plan.has_value()) << plan.error();
  auto p = dlp.programPlan(*plan, 0, SequenceTiming{});
  ASSERT_TRUE(p.has_value()) << p.error().message;
  ASSERT_TRUE(dlp.start().has_value());
  auto st = dlp.status();
  ASSERT_TRUE(st.has_value()) << st.error().message;
  std::printf("status: %s\n", st->text.c_str());
  EXPECT_TRUE(dlp.stop().has_value());
}

}  // namespace
}  // namespace procam::drivers
