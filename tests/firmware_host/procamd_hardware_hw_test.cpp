// procamd on a real unit (label hw): `procamd --unit FILE --mode timing` on the devices the unit
// file names. FILE is $PROCAM_HW_UNIT or hw/units/lc4500.yaml; the camera's V4L2 vendor trigger
// control is $PROCAM_HW_TRIGGER_CONTROL (0x...). Skips (77) without a GPIO chip, a video node or
// the DLPC350 on USB. It must run, lock to the projector's frame-start edges (procamd exits 1
// otherwise) and report its timing statistics.
#include <gtest/gtest.h>

#include <cstdlib>

#include "tests/firmware_host/procamd_hardware_devices.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/test_paths.hpp"

namespace procam {
namespace {

TEST(ProcamdHardware, TimingModeOnTheRealUnit) {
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
  EXPECT_NE(r.out.find("on the monotonic clock"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("frame-start edges"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("captures valid"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace procam
