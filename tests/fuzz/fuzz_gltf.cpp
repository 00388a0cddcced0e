// glTF 2.0 scenes (render/mesh_gltf.cpp, tinygltf), through loadGltf, which takes a path and
// picks the parser by extension: an input that starts with the binary magic "glTF" is written as
// a .glb, anything else as a .gltf (buffers and images as data: URIs inside it).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "render/mesh_io.hpp"
#include "tests/fuzz/fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  (void)procam::render::loadGltf(
      procam::fuzz::writeInput(binary ? "scene.glb" : "scene.gltf", data, size));
  return 0;
}
