// Installations (hw/installations/*.yaml) from memory: the same YAML front end as units, then
// the room, objects, devices, viewer path and clock sections (hw/sim/installation_reader.cpp).
// Textures resolve against the shipped installations' folder, so office1998.yaml's poster.png
// is found and decoded.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hw/sim/installation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)procam::hw::sim::parseInstallationText(text, "fuzz_installation.yaml",
                                               PROCAM_SOURCE_DIR "/hw/installations");
  return 0;
}
