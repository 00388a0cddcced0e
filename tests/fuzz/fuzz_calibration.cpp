// Calibration files in every layout procam reads (vision/calib_io.hpp: procam's rig, OpenCV's
// camera, the procam-calibration sample's XML, SLStudio's Kc/Kp), through readCalibration, which
// takes a path: the bounded reader, the nesting scanners, OpenCV's FileStorage parser the first
// bytes pick, the layout's fields and the matrix checks.
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_file.hpp"
#include "vision/calib_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)procam::vision::readCalibration(procam::fuzz::writeInput("calibration.yml", data, size));
  return 0;
}
