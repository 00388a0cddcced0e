#pragma once
// The tracker datagram (docs/tracker.md has it byte by byte with an example): one UDP datagram of
// exactly 72 bytes, little-endian, per measurement. Fixed size so that a short, long or foreign
// datagram is recognised from its length alone; doubles so that no precision is lost in transit
// (VRPN, the trackers' common relay, also sends doubles).
//
//   0  4  magic "PCTK"           16  8  timestamp, ns (i64)
//   4  1  version (1)            24 24  a: x, y, z (f64, mm)
//   5  1  payload kind           48 24  b: x, y, z (f64): right eye mm, or ipd mm, yaw rad, 0
//   6  2  flags (u16)
//   8  4  sequence (u32)
//  12  4  reserved (0)
#include <array>
#include <cstdint>
#include <expected>
#include <span>
#include <string>

#include <opencv2/core.hpp>

namespace procam::unit {

inline constexpr std::size_t kTrackerDatagramBytes = 72;
inline constexpr std::uint8_t kTrackerFormatVersion = 1;
inline constexpr std::array<std::uint8_t, 4> kTrackerMagic{'P', 'C', 'T', 'K'};
// Flag bit 0: the timestamp is on the sender's own clock (the receiver estimates the offset);
// clear: it is on the unit clock (CLOCK_MONOTONIC of the unit's host).
inline constexpr std::uint16_t kTrackerFlagSenderClock = 0x0001;

enum class TrackerPayload : std::uint8_t {
  kMono = 0,        // a: the eye (one viewpoint); b: zero
  kTwoEyes = 1,     // a: left eye, b: right eye
  kHeadIpdYaw = 2,  // a: head (midway between the eyes), b: (ipd mm, yaw rad, 0)
};

struct TrackerDatagram {
  std::uint32_t sequence = 0;
  std::int64_t timestamp_ns = 0;
  bool sender_clock = false;
  TrackerPayload payload = TrackerPayload::kMono;
  cv::Vec3d a{};
  cv::Vec3d b{};
};

// Positions outside this box are refused as absurd. The default is a room-sized box with a wide
// margin (x and y within 20 m of the world origin, z from -1 m to 5 m); a unit can narrow it to
// its installation's room.
struct TrackerBounds {
  cv::Vec3d min_mm{-20000.0, -20000.0, -1000.0};
  cv::Vec3d max_mm{20000.0, 20000.0, 5000.0};
};

std::array<std::uint8_t, kTrackerDatagramBytes> encodeTrackerDatagram(const TrackerDatagram& d);

// Every check the format makes: length, magic, version, kind, flags, finite numbers, positions
// in `bounds`, IPD or eye separation in [kMinIpdMm, kMaxIpdMm]. The message names the field, the
// value and what was expected.
std::expected<TrackerDatagram, std::string> decodeTrackerDatagram(
    std::span<const std::uint8_t> bytes, const TrackerBounds& bounds = {});

// The eyes a valid datagram describes ({left, right} or {eye, unused}) and their count.
int datagramEyes(const TrackerDatagram& d, std::array<cv::Vec3d, 2>& eyes_mm);

}  // namespace procam::unit
