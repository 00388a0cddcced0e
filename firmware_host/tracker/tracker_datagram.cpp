#include "firmware_host/tracker/tracker_datagram.hpp"

#include <bit>
#include <cmath>
#include <cstring>

#include "firmware_host/tracker/tracker_stereo.hpp"

namespace procam::unit {
namespace {

// Explicit little-endian packing, so the format does not depend on the host's byte order.
void putU(std::uint8_t* p, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint64_t getU(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}
void putVec(std::uint8_t* p, const cv::Vec3d& v) {
  for (int i = 0; i < 3; ++i) putU(p + 8 * i, std::bit_cast<std::uint64_t>(v[i]), 8);
}
cv::Vec3d getVec(const std::uint8_t* p) {
  cv::Vec3d v;
  for (int i = 0; i < 3; ++i) v[i] = std::bit_cast<double>(getU(p + 8 * i, 8));
  return v;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}
std::string vecText(const cv::Vec3d& v) {
  return "(" + num(v[0]) + ", " + num(v[1]) + ", " + num(v[2]) + ")";
}

std::expected<void, std::string> checkPosition(const char* field, const cv::Vec3d& p,
                                               const TrackerBounds& b) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(p[i]))
      return std::unexpected(std::string("field '") + field + "': value " + vecText(p) +
                             ": expected finite numbers (mm)");
    if (p[i] < b.min_mm[i] || p[i] > b.max_mm[i])
      return std::unexpected(std::string("field '") + field + "': value " + vecText(p) +
                             " mm: expected inside " + vecText(b.min_mm) + " to " +
                             vecText(b.max_mm) + " mm");
  }
  return {};
}

std::expected<void, std::string> checkIpd(const char* field, double ipd) {
  if (!(ipd >= kMinIpdMm && ipd <= kMaxIpdMm))
    return std::unexpected(std::string("field '") + field + "': value " + num(ipd) +
                           " mm: expected " + num(kMinIpdMm) + " to " + num(kMaxIpdMm) + " mm");
  return {};
}

}  // namespace

std::array<std::uint8_t, kTrackerDatagramBytes> encodeTrackerDatagram(const TrackerDatagram& d) {
  std::array<std::uint8_t, kTrackerDatagramBytes> out{};
  std::memcpy(out.data(), kTrackerMagic.data(), 4);
  out[4] = kTrackerFormatVersion;
  out[5] = static_cast<std::uint8_t>(d.payload);
  putU(&out[6], d.sender_clock ? kTrackerFlagSenderClock : 0, 2);
  putU(&out[8], d.sequence, 4);
  putU(&out[16], static_cast<std::uint64_t>(d.timestamp_ns), 8);
  putVec(&out[24], d.a);
  putVec(&out[48], d.b);
  return out;
}

std::expected<TrackerDatagram, std::string> decodeTrackerDatagram(
    std::span<const std::uint8_t> bytes, const TrackerBounds& bounds) {
  if (bytes.size() != kTrackerDatagramBytes)
    return std::unexpected("length " + std::to_string(bytes.size()) + " bytes: expected " +
                           std::to_string(kTrackerDatagramBytes));
  const std::uint8_t* p = bytes.data();
  if (std::memcmp(p, kTrackerMagic.data(), 4) != 0)
    return std::unexpected("field 'magic': expected \"PCTK\"");
  if (p[4] != kTrackerFormatVersion)
    return std::unexpected("field 'version': value " + std::to_string(p[4]) + ": expected " +
                           std::to_string(kTrackerFormatVersion));
  if (p[5] > static_cast<std::uint8_t>(TrackerPayload::kHeadIpdYaw))
    return std::unexpected("field 'kind': value " + std::to_string(p[5]) +
                           ": expected 0 (mono), 1 (two eyes) or 2 (head, ipd, yaw)");
  const auto flags = static_cast<std::uint16_t>(getU(p + 6, 2));
  if ((flags & ~kTrackerFlagSenderClock) != 0)
    return std::unexpected("field 'flags': value " + std::to_string(flags) +
                           ": expected only bit 0 (sender clock) in version 1");
  TrackerDatagram d;
  d.payload = static_cast<TrackerPayload>(p[5]);
  d.sender_clock = (flags & kTrackerFlagSenderClock) != 0;
  d.sequence = static_cast<std::uint32_t>(getU(p + 8, 4));
  d.timestamp_ns = static_cast<std::int64_t>(getU(p + 16, 8));
  d.a = getVec(p + 24);
  d.b = getVec(p + 48);
  switch (d.payload) {
    case TrackerPayload::kMono:
      if (auto r = checkPosition("eye", d.a, bounds); !r) return std::unexpected(r.error());
      break;
    case TrackerPayload::kTwoEyes: {
      if (auto r = checkPosition("left eye", d.a, bounds); !r) return std::unexpected(r.error());
      if (auto r = checkPosition("right eye", d.b, bounds); !r) return std::unexpected(r.error());
      if (auto r = checkIpd("eye separation", cv::norm(d.b - d.a)); !r)
        return std::unexpected(r.error());
      break;
    }
    case TrackerPayload::kHeadIpdYaw:
      if (auto r = checkPosition("head", d.a, bounds); !r) return std::unexpected(r.error());
      if (auto r = checkIpd("ipd", d.b[0]); !r) return std::unexpected(r.error());
      if (!std::isfinite(d.b[1]))
        return std::unexpected("field 'yaw': value " + num(d.b[1]) + ": expected finite radians");
      break;
  }
  return d;
}

int datagramEyes(const TrackerDatagram& d, std::array<cv::Vec3d, 2>& eyes_mm) {
  switch (d.payload) {
    case TrackerPayload::kTwoEyes:
      eyes_mm = {d.a, d.b};
      return 2;
    case TrackerPayload::kHeadIpdYaw:
      eyes_mm = eyesFromHead(d.a, d.b[0], d.b[1]);
      return 2;
    case TrackerPayload::kMono:
      break;
  }
  eyes_mm = {d.a, d.a};
  return 1;
}

}  // namespace procam::unit
