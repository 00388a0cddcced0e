// Unit calibrations (every camera and projector of a unit, firmware_host/rig_calibration/
// unit_calibration_io.hpp), through readUnitCalibration, which takes a path.
#include <cstddef>
#include <cstdint>

#include "firmware_host/rig_calibration/unit_calibration_io.hpp"
#include "tests/fuzz/fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)procam::unit::readUnitCalibration(
      procam::fuzz::writeInput("unit_calibration.yml", data, size));
  return 0;
}
