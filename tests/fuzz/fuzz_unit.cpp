// Unit descriptions (hw/units/*.yaml) from memory: the nesting scan, yaml-cpp and every section's
// checks (hw/unit_description.cpp). Relative paths in the text resolve but are not opened.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hw/unit_description.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  (void)procam::hw::parseUnitText(text, "fuzz_unit.yaml");
  return 0;
}
