// Tracker paths (procam track-send --path, the simulated viewer's walk) from memory:
// parseTrackerPath, then the path sampled at its ends and middle.
#include <cstddef>
#include <cstdint>
#include <string>

#include "firmware_host/tracker/tracker_path.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto path = procam::unit::parseTrackerPath(text, "fuzz_path.txt");
  if (path) {
    const double end = path->durationS();
    for (double t : {0.0, end / 2, end}) (void)path->at(t);
  }
  return 0;
}
