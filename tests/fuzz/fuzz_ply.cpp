// PLY clouds and meshes (vision/ply_io.hpp: ascii and both binary byte orders), through readPly,
// which takes a path; render's loadPly and procam register read through it.
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_file.hpp"
#include "vision/ply_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)procam::vision::readPly(procam::fuzz::writeInput("input.ply", data, size));
  return 0;
}
