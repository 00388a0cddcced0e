// Tracker datagrams (docs/tracker.md) as the UDP receiver gets them: decodeTrackerDatagram on
// the datagram's bytes, and the eyes of any it accepts.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware_host/tracker/tracker_datagram.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto d = procam::unit::decodeTrackerDatagram(std::span(data, size));
  if (d) {
    std::array<cv::Vec3d, 2> eyes;
    (void)procam::unit::datagramEyes(*d, eyes);
  }
  return 0;
}
