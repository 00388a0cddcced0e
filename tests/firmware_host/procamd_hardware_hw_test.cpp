// procamd on a real unit (label hw): `procamd --unit FILE --mode timing` on the devices the unit
// file names. FILE is $PROCAM_HW_UNIT or hw/units/lc4500.yaml; the camera's V4L2 vendor trigger
// control is $PROCAM_HW_TRIGGER_CONTROL (0x...). Skips (77) without a GPIO chip, a video node or
// the DLPC350 on USB. It must run, lock to the projector's frame-start edges (procamd exits 1
// otherwise), and its report's counters, which come from the devices' answers, must add up: the
// projector's edges seen, every trigger the executive fired pulsed on the GPIO line, frames from
// the camera matched to them, no device error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <optional>
#include <regex>
#include <sstream>

#include "tests/firmware_host/procamd_hardware_devices.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/test_paths.hpp"

namespace procam {
namespace {

// The number on the report line "  NAME: N" (the unit's and the devices' counters).
std::optional<std::uint64_t> counter(const std::string& out, const std::string& name) {
  std::istringstream lines(out);
  std::string line;
  const std::string key = "  " + name + ": ";
  while (std::getline(lines, line))
    if (line.rfind(key, 0) == 0 &&
        line.find_first_not_of("0123456789", key.size()) == std::string::npos &&
        line.size() > key.size())
      return std::stoull(line.substr(key.size()));
  return std::nullopt;
}

// The first match's groups, empty when the report lacks the line.
std::vector<std::string> groups(const std::string& out, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex(pattern))) return {};
  return std::vector<std::string>(m.begin() + 1, m.end());
}

TEST(ProcamdHardware, TimingModeOnTheRealUnitCountsWhatTheDevicesDid) {
  PROCAM_SKIP_WITHOUT(test::lc4500DevicesPresent(),
                      "no /dev/gpiochip*, /dev/video* or DLPC350 (0451:6401) on USB");
  const char* unit_env = std::getenv("PROCAM_HW_UNIT");
  const std::string unit =
      unit_env != nullptr ? unit_env : (test::sourceDir() / "hw/units/lc4500.yaml").string();
  const char* control = std::getenv("PROCAM_HW_TRIGGER_CONTROL");
  const auto r = test::runCommand(
      std::string(PROCAMD_BIN) + " --unit " + unit + " --mode timing --duration 5s" +
      (control != nullptr ? std::string(" --trigger-control ") + control : std::string()));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const std::string& out = r.out;

  // The frames asked for (5 s at the unit's rate) are all accounted for: processed or skipped.
  const auto asked = groups(out, R"(running (\d+) frames \([0-9.]+ s\) on the monotonic clock)");
  ASSERT_EQ(asked.size(), 1u) << out;
  const auto run =
      groups(out, R"(frames (\d+) \(skipped (\d+)\), triggers (\d+), invalidated captures )"
                  R"((\d+) \(late (\d+), skipped frame (\d+)\))");
  ASSERT_EQ(run.size(), 6u) << out;
  const std::uint64_t frames = std::stoull(run[0]), skipped = std::stoull(run[1]),
                      triggers = std::stoull(run[2]);
  EXPECT_EQ(frames + skipped, std::stoull(asked[0])) << out;
  EXPECT_GT(triggers, 0u) << out;

  // Locked to the projector: its period is the lock's estimate from the edges, inside the
  // unit file's 500 ppm (the lock refuses estimates outside it), from at least the 8 edges
  // locking takes.
  const auto lock = groups(out, R"(frame lock: (\w+), period ([0-9.]+) ns)");
  ASSERT_EQ(lock.size(), 2u) << out;
  EXPECT_EQ(lock[0], "locked") << out;
  EXPECT_LE(std::abs(std::stod(lock[1]) / 16'666'667.0 - 1.0), 500e-6) << out;
  const auto edges = counter(out, "frame-start edges");
  ASSERT_TRUE(edges) << out;
  EXPECT_GE(*edges, 8u) << out;

  // The GPIO line pulsed for every trigger fired (invalid ones are pulsed too: their frames are
  // matched and then dropped), and no device reported an error.
  EXPECT_EQ(counter(out, "trigger pulses"), triggers) << out;
  for (const char* errors : {"edge read errors", "trigger write errors", "scanout errors",
                             "camera errors", "USB errors"})
    EXPECT_EQ(counter(out, errors), 0u) << errors << "\n" << out;

  // The camera's frames: some valid, and no more matched to triggers (valid, late, before the
  // lock) plus triggers missed than there were triggers: each trigger gives one frame or a miss.
  const auto captures = counter(out, "captures"), valid = counter(out, "captures valid");
  const auto unlocked = counter(out, "invalid: frame lock not locked"),
             late = counter(out, "invalid: late trigger"),
             unmatched = counter(out, "invalid: unmatched"),
             missed = counter(out, "missed triggers");
  ASSERT_TRUE(captures && valid && unlocked && late && unmatched && missed) << out;
  EXPECT_GT(*valid, 0u) << out;
  EXPECT_EQ(*valid + *unlocked + *late + *unmatched, *captures) << out;
  EXPECT_LE(*valid + *unlocked + *late + *missed, triggers) << out;
  EXPECT_EQ(counter(out, "triggers"), triggers) << out;
}

}  // namespace
}  // namespace procam
