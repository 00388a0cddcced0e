// procamd without --simulate on a machine without the unit's devices (CI, this VM): it refuses
// with one line per missing device, naming the unit file, the device entry, the key and value,
// and what was expected, exits 1, and writes nothing (no output folder).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "tests/firmware_host/procamd_hardware_devices.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/test_paths.hpp"

namespace procam {
namespace {

namespace fs = std::filesystem;

TEST(ProcamdHardware, RefusesWithoutTheDevicesAndWritesNothing) {
  PROCAM_SKIP_WITHOUT(!test::lc4500DevicesPresent(), "this machine has the lc4500's devices");
  const fs::path out =
      fs::temp_directory_path() / ("procamd_hardware_cli_test_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string unit = (test::sourceDir() / "hw/units/lc4500.yaml").string();
  const auto r = test::runCommand(std::string(PROCAMD_BIN) + " --unit " + unit +
                                  " --mode timing --duration 1s --out " + out.string());
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("hardware mode: "), std::string::npos) << r.out;
  // The DLPC350 is looked for on USB whatever else is there.
  EXPECT_NE(r.out.find(unit + ": projectors[0] 'lc4500' usb '0451:6401': "), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("expected the projector's DLPC350 on USB"), std::string::npos) << r.out;
  if (!test::anyDevNode("video")) {
    EXPECT_NE(r.out.find("cameras[0] 'cam0' device '/dev/video0': "), std::string::npos) << r.out;
  }
  if (!test::anyDevNode("gpiochip")) {
    EXPECT_NE(r.out.find("frame_start_line 'gpiochip0:17': "), std::string::npos) << r.out;
  }
  EXPECT_FALSE(fs::exists(out)) << "nothing may be written when devices are missing";
  // Nothing ran: no timing statistics were printed.
  EXPECT_EQ(r.out.find("running "), std::string::npos) << r.out;

  // The scan mode refuses the same way before it opens its output folder.
  const auto s = test::runCommand(std::string(PROCAMD_BIN) + " --unit " + unit +
                                  " --mode scan --out " + out.string());
  EXPECT_EQ(s.exit_code, 1) << s.out;
  EXPECT_FALSE(fs::exists(out));
}

TEST(ProcamdHardware, CalibrateOnHardwareNeedsABoardBeforeOpeningDevices) {
  const std::string unit = (test::sourceDir() / "hw/units/lc4500.yaml").string();
  const auto r =
      test::runCommand(std::string(PROCAMD_BIN) + " --unit " + unit + " --mode calibrate");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--mode calibrate without --simulate needs --board chess:COLSxROWS:MM"),
            std::string::npos)
      << r.out;
  const auto bad = test::runCommand(std::string(PROCAMD_BIN) + " --unit " + unit +
                                    " --mode calibrate --board chess:9by6:70");
  EXPECT_EQ(bad.exit_code, 2) << bad.out;
  EXPECT_NE(bad.out.find("--board"), std::string::npos) << bad.out;
  const auto views = test::runCommand(std::string(PROCAMD_BIN) + " --unit " + unit +
                                      " --mode calibrate --board chess:9x6:70 --views 2");
  EXPECT_EQ(views.exit_code, 2) << views.out;
  EXPECT_NE(views.out.find("--views '2': expected 3 to 9"), std::string::npos) << views.out;
}

}  // namespace
}  // namespace procam
