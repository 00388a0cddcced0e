#include "drivers/dlpc350_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace procam::drivers::dlpc350 {

std::string validationFlagNames(std::uint8_t status) {
  std::string s;
  auto add = [&](const char* name) {
    if (!s.empty()) s += "; ";
    s += name;
  };
  if (status & kValidBadExposurePeriod) add("exposure or period out of range");
  if (status & kValidBadPatternNumber) add("pattern number out of range");
  if (status & kValidDarkGapTooShort) add("period minus exposure under 230 us");
  for (int bit : {2, 3, 5, 6})
    if (status & (1u << bit)) add(("status bit " + std::to_string(bit)).c_str());
  return s.empty() ? "no error bits" : s;
}

std::vector<Report> encodeMessage(bool read, std::uint8_t sequence, Command command,
                                  std::span<const std::uint8_t> params) {
  // The whole message as one byte string, then cut into reports: only the first has the header
  // because the length field in it covers every piece.
  std::vector<std::uint8_t> bytes;
  const std::size_t length = 2 + params.size();
  bytes.reserve(kHeaderSize + length);
  bytes.push_back(static_cast<std::uint8_t>((read ? kFlagRead : 0) | kFlagReply));
  bytes.push_back(sequence);
  bytes.push_back(static_cast<std::uint8_t>(length & 0xFF));
  bytes.push_back(static_cast<std::uint8_t>(length >> 8));
  bytes.push_back(command.cmd3);  // low byte of (CMD2 << 8) | CMD3
  bytes.push_back(command.cmd2);
  bytes.insert(bytes.end(), params.begin(), params.end());
  std::vector<Report> reports((bytes.size() + kReportSize - 1) / kReportSize);
  for (std::size_t i = 0; i < reports.size(); ++i) {
    reports[i].fill(0);
    const std::size_t from = i * kReportSize;
    const std::size_t n = std::min(kReportSize, bytes.size() - from);
    std::copy_n(bytes.begin() + static_cast<std::ptrdiff_t>(from), n, reports[i].begin());
  }
  return reports;
}

ReplyHeader decodeReplyHeader(const Report& r) {
  return ReplyHeader{r[0], r[1], static_cast<std::uint16_t>(r[2] | (r[3] << 8))};
}

std::size_t reportsForReply(std::size_t length) {
  return (kHeaderSize + length + kReportSize - 1) / kReportSize;
}

std::array<std::uint8_t, 3> packEntry(const PatternEntry& e) {
  std::uint32_t v = static_cast<std::uint32_t>(e.trigger) & 0x3u;
  v |= (static_cast<std::uint32_t>(e.pattern) & 0x3Fu) << 2;
  v |= (static_cast<std::uint32_t>(e.bit_depth) & 0xFu) << 8;
  v |= (static_cast<std::uint32_t>(e.leds) & 0x7u) << 12;
  v |= (e.invert ? 1u : 0u) << 16;
  v |= (e.insert_black ? 1u : 0u) << 17;
  v |= (e.buffer_swap ? 1u : 0u) << 18;
  v |= (e.trig_out_prev ? 1u : 0u) << 19;
  return {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
          static_cast<std::uint8_t>(v >> 16)};
}

std::expected<std::uint8_t, std::string> trigDelayCode(sched::Nanos delay) {
  const double steps = static_cast<double>(delay.count()) / kTrigDelayStepNs;
  const long code = kTrigDelayZeroCode + std::lround(steps);
  if (code < 0 || code > 255) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "trigger-out delay %lld ns: expected %.1f to %.1f ns (codes 0-255, 187 = 0, "
                  "107.2 ns a step)",
                  static_cast<long long>(delay.count()), -kTrigDelayZeroCode * kTrigDelayStepNs,
                  (255 - kTrigDelayZeroCode) * kTrigDelayStepNs);
    return std::unexpected(std::string(buf));
  }
  return static_cast<std::uint8_t>(code);
}

void putU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}

std::string hexBytes(std::span<const std::uint8_t> bytes, std::size_t max) {
  std::string s;
  char buf[4];
  for (std::size_t i = 0; i < bytes.size() && i < max; ++i) {
    std::snprintf(buf, sizeof buf, i ? " %02X" : "%02X", bytes[i]);
    s += buf;
  }
  if (bytes.size() > max) s += " ...";
  return s;
}

std::string commandText(Command c) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%02X %02X", c.cmd2, c.cmd3);
  return "'" + std::string(c.name) + "' (" + buf + ")";
}

}  // namespace procam::drivers::dlpc350
