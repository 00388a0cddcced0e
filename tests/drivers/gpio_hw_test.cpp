// A real GPIO chip through libgpiod 1.6: toggle one output line 1000 times through the bulk
// request and time each set(). The line is named by PROCAM_TEST_GPIO ("gpiochip0:17"), because
// toggling an arbitrary line of a real board can do harm. Skips (exit 77) without a chip or
// without the variable.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "drivers/gpiod_chip.hpp"
#include "sched/monotonic_clock.hpp"

namespace procam::drivers {
namespace {

TEST(GpioHardware, ToggleALine1000Times) {
  bool any = false;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator("/dev", ec))
    if (e.path().filename().string().rfind("gpiochip", 0) == 0) any = true;
  if (!any) GTEST_SKIP() << "no /dev/gpiochip*";
  const char* spec = std::getenv("PROCAM_TEST_GPIO");
  if (spec == nullptr) GTEST_SKIP() << "set PROCAM_TEST_GPIO=chip:line to a line safe to toggle";
  const std::string s(spec);
  const auto colon = s.find(':');
  ASSERT_NE(colon, std::string::npos) << "PROCAM_TEST_GPIO '" << s << "': expected chip:line";
  auto chip = openGpiodChip(s.substr(0, colon));
  ASSERT_TRUE(chip.has_value()) << chip.error().message;
  const unsigned line = static_cast<unsigned>(std::stoul(s.substr(colon + 1)));
  auto out = (*chip)->requestOutputs(OutputRequest{{line}, "procam-hw-test", false, 0});
  ASSERT_TRUE(out.has_value()) << out.error().message;
  sched::MonotonicClock clock;
  std::vector<std::int64_t> ns;
  for (int i = 0; i < 1000; ++i) {
    const auto t0 = clock.now();
    ASSERT_TRUE((*out)->set(static_cast<std::uint64_t>(i & 1)).has_value()) << "toggle " << i;
    ns.push_back((clock.now() - t0).count());
  }
  std::sort(ns.begin(), ns.end());
  std::printf("set(): median %lld ns, 99%% %lld ns, max %lld ns\n", static_cast<long long>(ns[500]),
              static_cast<long long>(ns[990]), static_cast<long long>(ns.back()));
}

}  // namespace
}  // namespace procam::drivers
