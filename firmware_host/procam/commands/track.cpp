// procam track-send: a small tracker sender for tests and field use. It plays a recorded path or
// a circle as tracker datagrams (docs/tracker.md) to a unit's UDP tracker port, stamped on this
// host's unit clock (CLOCK_MONOTONIC), or, with --sender-clock, flagged as another clock so the
// receiver estimates the offset.
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>
#include <string>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/duration.hpp"
#include "firmware_host/cli/endpoint.hpp"
#include "firmware_host/cli/numbers.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "firmware_host/tracker/tracker_datagram.hpp"
#include "firmware_host/tracker/tracker_path.hpp"
#include "firmware_host/tracker/tracker_stereo.hpp"
#include "sched/monotonic_clock.hpp"

namespace procam {
namespace {

int bad(const char* program, const std::string& message) {
  procam::cli::printError(program, message);
  return cli::kExitBadInput;
}

// The address as an IPv4 socket address (host names resolved once, before sending).
std::optional<sockaddr_in> resolve(const cli::HostPort& to) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (::getaddrinfo(to.host.c_str(), nullptr, &hints, &res) != 0 || res == nullptr)
    return std::nullopt;
  sockaddr_in addr = *reinterpret_cast<const sockaddr_in*>(res->ai_addr);
  ::freeaddrinfo(res);
  addr.sin_port = htons(static_cast<std::uint16_t>(to.port));
  return addr;
}

int runTrackSend(int argc, char** argv) {
  cli::ArgParser args(argv[0],
                      "Sends tracker datagrams (docs/tracker.md) to a unit's UDP tracker: a "
                      "recorded path (--path FILE: lines 't_s x y z [x2 y2 z2]', mm) or a "
                      "horizontal circle (--circle CX,CY,CZ,R in mm), at --rate per second, "
                      "timestamped on this host's CLOCK_MONOTONIC.");
  cli::HostPort to;
  std::optional<std::string> path_file;
  std::optional<std::array<double, 4>> circle;
  sched::Nanos period{}, duration{};
  long long count = -1;
  double rate = 0, ipd = 0.0;
  std::uint32_t first_seq = 0;
  bool sender_clock = false;
  const std::string ipd_range =
      std::to_string(unit::kMinIpdMm) + " to " + std::to_string(unit::kMaxIpdMm) + " mm";
  args.option("--to", "HOST:PORT", "the unit's tracker address", to,
              cli::hostPort(cli::PortZero::kRefused, "127.0.0.1:7800"), cli::required())
      .option("--path", "FILE", "path file to play (ends with the file)", path_file)
      .option("--circle", "CX,CY,CZ,R", "circle centre and radius, mm", circle,
              cli::numbers<4>("CX,CY,CZ,R in mm with R > 0"))
      .option("--period", "DURATION", "time for one turn of the circle", period, cli::parseDuration,
              cli::byDefault("4s"))
      .option("--duration", "DURATION", "how long to send a circle", duration, cli::parseDuration,
              cli::byDefault("10s"))
      .option("--count", "N", "stop after N datagrams", count,
              cli::whole(1LL, std::numeric_limits<long long>::max(), "N >= 1"))
      .option("--rate", "HZ", "datagrams per second", rate,
              cli::decimal(0.1, 10000, "0.1 to 10000 per second"), cli::byDefault("120"))
      .option("--ipd", "MM", "send two eyes: head + this IPD + heading of travel (kind 2)", ipd,
              cli::decimal(unit::kMinIpdMm, unit::kMaxIpdMm, ipd_range))
      .option("--start-sequence", "N", "first sequence number", first_seq,
              cli::whole<std::uint32_t>(0, 0xFFFFFFFFu, "0 to 4294967295"), cli::byDefault("0"))
      .flag("--sender-clock", "flag the timestamps as the sender's clock (the unit estimates it)",
            sender_clock);
  if (auto rc = args.parse(argc, argv)) return *rc;
  const char* prog = argv[0];

  const auto addr = resolve(to);
  if (!addr) return args.refuse("--to", "a host that resolves to an IPv4 address");
  if (path_file.has_value() == circle.has_value())
    return bad(prog, "expected exactly one of --path FILE and --circle CX,CY,CZ,R");
  if (circle && (*circle)[3] <= 0) return args.refuse("--circle", "CX,CY,CZ,R in mm with R > 0");

  std::optional<unit::TrackerPath> path;
  cv::Vec3d centre;
  double radius = 0, period_s = 0, duration_s = 0;
  if (path_file) {
    auto p = unit::loadTrackerPath(*path_file);
    if (!p) return bad(prog, p.error());
    path = std::move(*p);
    duration_s = path->durationS();
  } else {
    centre = cv::Vec3d((*circle)[0], (*circle)[1], (*circle)[2]);
    radius = (*circle)[3];
    period_s = static_cast<double>(period.count()) * 1e-9;
    duration_s = static_cast<double>(duration.count()) * 1e-9;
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
    d.sender_clock = sender_clock;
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
      std::fprintf(stderr, "%s: sendto %s: %s\n", prog, to.text().c_str(), std::strerror(errno));
      rc = cli::kExitFailure;
      break;
    }
    ++sent;
  }
  ::close(fd);
  std::printf("sent %lld datagrams to %s (sequence %llu to %llu)\n", sent, to.text().c_str(),
              static_cast<unsigned long long>(first_seq),
              first_seq + static_cast<unsigned long long>(sent > 0 ? sent - 1 : 0));
  return rc;
}

}  // namespace
}  // namespace procam

PROCAM_COMMAND("track-send", "play a path or a circle as tracker datagrams to a unit (UDP)",
               procam::runTrackSend);
