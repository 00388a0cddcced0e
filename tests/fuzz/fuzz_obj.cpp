// Wavefront OBJ meshes (render/mesh_obj.cpp), through loadObj, which takes a path. Beside the
// input lie a material library and a texture it may name (mtllib material.mtl, usemtl wall), so
// the material and texture paths are reached too; the library itself is fixed.
#include <cstddef>
#include <cstdint>
#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "render/mesh_io.hpp"
#include "tests/fuzz/fuzz_file.hpp"

namespace {

void writeMaterials() {
  std::ofstream(procam::fuzz::fuzzDir() / "material.mtl")
      << "newmtl wall\nKd 0.8 0.7 0.6\nmap_Kd texture.png\nnewmtl plain\nKd 0.2 0.3 0.4\n";
  cv::imwrite((procam::fuzz::fuzzDir() / "texture.png").string(),
              cv::Mat(4, 4, CV_8UC3, cv::Scalar(10, 200, 90)));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const bool written = (writeMaterials(), true);
  (void)written;
  (void)procam::render::loadObj(procam::fuzz::writeInput("input.obj", data, size));
  return 0;
}
