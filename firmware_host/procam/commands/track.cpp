// procam track-send: a small tracker sender for tests and field use. It plays a recorded path or
// a circle as tracker datagrams (docs/tracker.md) to a unit's UDP tracker port, stamped on this
// host's unit clock (CLOCK_MONOTONIC), or, with --sender-clock, flagged as another clock so the
// receiver estimates the offset.
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/duration.hpp"
#include "firmware_host/tracker/tracker_datagram.hpp"
#include "firmware_host/tracker/tracker_path.hpp"
#include "firmware_host/tracker/tracker_stereo.hpp"
#include "sched/monotonic_clock.hpp"

namespace procam {
namespace {

int bad(const char* program, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", program, message.c_str());
  return cli::kExitBadInput;
}

std::optional<std::vector<double>> numbers(const std::string& text, std::size_t count) {
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = std::min(text.find(',', pos), text.size());
    const std::string part = text.substr(pos, comma - pos);
    char* end = nullptr;
    const double x = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != '\0' || !std::isfinite(x)) return std::nullopt;
    v.push_back(x);
    pos = comma + 1;
  }
  if (v.size() != count) return std::nullopt;
  return v;
}

// "HOST:PORT" -> an IPv4 socket address (host names resolved once, before sending).
std::expected<sockaddr_in, std::string> resolve(const std::string& to) {
  const auto colon = to.rfind(':');
  const auto fail = [&] {
    return std::unexpected("--to '" + to + "': expected HOST:PORT with an IPv4 host and a port " +
                           "from 1 to 65535, e.g. 127.0.0.1:7800");
  };
  if (colon == std::string::npos || colon == 0) return fail();
  const std::string host = to.substr(0, colon), port = to.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p < 1 || p > 65535) return fail();
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (::getaddrinfo(host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr) return fail();
  sockaddr_in addr = *reinterpret_cast<const sockaddr_in*>(res->ai_addr);
  ::freeaddrinfo(res);
  addr.sin_port = htons(static_cast<std::uint16_t>(p));
  return addr;
}

int runTrackSend(int argc, char** argv) {
  cli::ArgParser args(argv[0],
                      "Sends tracker datagrams (docs/tracker.md) to a unit's UDP tracker: a "
                      "recorded path (--path FILE: lines 't_s x y z [x2 y2 z2]', mm) or a "
                      "horizontal circle (--circle CX,CY,CZ,R in mm), at --rate per second, "
                      "timestamped on this host's CLOCK_MONOTONIC.");
  args.option("--to", "HOST:PORT", "the unit's tracker address", true)
      .option("--path", "FILE", "path file to play (ends with the file)")
      .option("--circle", "CX,CY,CZ,R", "circle centre and radius, mm")
      .option("--period", "DURATION", "time for one turn of the circle", false, "4s")
      .option("--duration", "DURATION", "how long to send a circle", false, "10s")
      .option("--count", "N", "stop after N datagrams")
      .option("--rate", "HZ", "datagrams per second", false, "120")
      .option("--ipd", "MM", "send two eyes: head + this IPD + heading of travel (kind 2)")
      .option("--start-sequence", "N", "first sequence number", false, "0")
      .flag("--sender-clock", "flag the timestamps as the sender's clock (the unit estimates it)");
  if (auto rc = args.parse(argc, argv)) return *rc;
  const char* prog = argv[0];

  auto addr = resolve(*args.get("--to"));
  if (!addr) return bad(prog, addr.error());
  if (args.has("--path") == args.has("--circle"))
    return bad(prog, "expected exactly one of --path FILE and --circle CX,CY,CZ,R");
  const auto rate_v = numbers(*args.get("--rate"), 1);
  const double rate = rate_v ? (*rate_v)[0] : 0.0;
  if (!(rate >= 0.1 && rate <= 10000))
    return bad(prog, "--rate '" + *args.get("--rate") + "': expected 0.1 to 10000 per second");
  long long count = -1;
  if (auto c = args.get("--count")) {
    char* end = nullptr;
    count = std::strtoll(c->c_str(), &end, 10);
    if (*end != '\0' || count < 1) return bad(prog, "--count '" + *c + "': expected N >= 1");
  }
  double ipd = 0.0;
  if (auto i = args.get("--ipd")) {
    const auto v = numbers(*i, 1);
    ipd = v ? (*v)[0] : 0.0;
    if (!(ipd >= unit::kMinIpdMm && ipd <= unit::kMaxIpdMm))
      return bad(prog, "--ipd '" + *i + "': expected " + std::to_string(unit::kMinIpdMm) + " to " +
                           std::to_string(unit::kMaxIpdMm) + " mm");
  }
  char* end = nullptr;
  const std::string seq_text = *args.get("--start-sequence");
  const unsigned long long first_seq = std::strtoull(seq_text.c_str(), &end, 10);
  if (*end != '\0' || seq_text.empty() || first_seq > 0xFFFFFFFFull)
    return bad(prog, "--start-sequence '" + seq_text + "': expected 0 to 4294967295");

  std::optional<unit::TrackerPath> path;
  cv::Vec3d centre;
  double radius = 0, period_s = 0, duration_s = 0;
  if (auto file = args.get("--path")) {
    auto p = unit::loadTrackerPath(*file);
    if (!p) return bad(prog, p.error());
    path = std::move(*p);
    duration_s = path->durationS();
  } else {
    auto c = numbers(*args.get("--circle"), 4);
    if (!c || (*c)[3] <= 0)
      return bad(prog,
                 "--circle '" + *args.get("--circle") + "': expected CX,CY,CZ,R in mm with R > 0");
    centre = cv::Vec3d((*c)[0], (*c)[1], (*c)[2]);
    radius = (*c)[3];
    auto period = cli::parseDuration("--period", *args.get("--period"));
    if (!period) return bad(prog, period.error());
    auto duration = cli::parseDuration("--duration", *args.get("--duration"));
    if (!duration) return bad(prog, duration.error());
    period_s = static_cast<double>(period->count()) * 1e-9;
    duration_s = static_cast<double>(duration->count()) * 1e-9;
  }

  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return bad(prog, std::string("socket: ") + std::strerror(errno));
  sched::MonotonicClock clock;
  const sched::TimePoint start = clock.now();
  const auto step_ns = static_cast<std::int64_t>(std::llround(1e9 / rate));
  long long sent = 0;
  int rc = cli::kExitOk;
  for (long long k = 0; count < 0 || k < count; ++k) {
    const double t_s = static_cast<double>(k * step_ns) * 1e-9;
    if (t_s > duration_s && count < 0) break;
    const sched::TimePoint when = start + sched::Nanos(k * step_ns);
    clock.sleepUntil(when);
    unit::TrackerDatagram d;
    d.sequence = static_cast<std::uint32_t>(first_seq + static_cast<unsigned long long>(k));
    d.timestamp_ns = sched::toNanos(when);
    d.sender_clock = args.has("--sender-clock");
    cv::Vec3d head;
    double yaw = 0.0;
    if (path) {
      const unit::PathPoint p = path->at(t_s);
      if (p.count == 2) {
        d.payload = unit::TrackerPayload::kTwoEyes;
        d.a = p.eye_mm[0];
        d.b = p.eye_mm[1];
      }
      head = p.eye_mm[0];
      const unit::PathPoint ahead = path->at(t_s + 0.02);
      const cv::Vec3d v = ahead.eye_mm[0] - head;
      yaw = std::atan2(v[1], v[0]);
    } else {
      head = unit::circlePosition(centre, radius, period_s, t_s, &yaw);
    }
    if (d.payload != unit::TrackerPayload::kTwoEyes) {
      d.a = head;
      if (ipd > 0) {
        d.payload = unit::TrackerPayload::kHeadIpdYaw;
        d.b = cv::Vec3d(ipd, yaw, 0.0);
      }
    }
    const auto bytes = unit::encodeTrackerDatagram(d);
    if (::sendto(fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&*addr),
                 sizeof *addr) != static_cast<ssize_t>(bytes.size())) {
      std::fprintf(stderr, "%s: sendto %s: %s\n", prog, args.get("--to")->c_str(),
                   std::strerror(errno));
      rc = cli::kExitFailure;
      break;
    }
    ++sent;
  }
  ::close(fd);
  std::printf("sent %lld datagrams to %s (sequence %llu to %llu)\n", sent,
              args.get("--to")->c_str(), first_seq,
              first_seq + static_cast<unsigned long long>(sent > 0 ? sent - 1 : 0));
  return rc;
}

}  // namespace
}  // namespace procam

PROCAM_COMMAND("track-send", "play a path or a circle as tracker datagrams to a unit (UDP)",
               procam::runTrackSend);
