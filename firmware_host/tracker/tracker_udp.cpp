#include "firmware_host/tracker/tracker_udp.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>

namespace procam::unit {
namespace {
constexpr int kMaxDatagramsPerPoll = 4096;
}  // namespace

std::expected<std::unique_ptr<UdpTracker>, std::string> UdpTracker::open(UdpTrackerConfig config) {
  const std::string where = "udp tracker " + config.address + ":" + std::to_string(config.port);
  if (config.port < 0 || config.port > 65535)
    return std::unexpected(where + ": port " + std::to_string(config.port) +
                           ": expected 0 to 65535");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(config.port));
  if (inet_pton(AF_INET, config.address.c_str(), &addr.sin_addr) != 1)
    return std::unexpected(where + ": address '" + config.address +
                           "': expected an IPv4 address such as 127.0.0.1");
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::unexpected(where + ": socket: " + std::strerror(errno));
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    return std::unexpected(where + ": bind: " + why);
  }
  socklen_t len = sizeof addr;
  if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    return std::unexpected(where + ": getsockname: " + why);
  }
  return std::unique_ptr<UdpTracker>(new UdpTracker(std::move(config), fd, ntohs(addr.sin_port)));
}

UdpTracker::UdpTracker(UdpTrackerConfig config, int fd, int port)
    : config_(std::move(config)), fd_(fd), port_(port), predictor_(config_.prediction) {
  config_.offset_window = std::max(config_.offset_window, 1);
}

UdpTracker::~UdpTracker() {
  if (fd_ >= 0) ::close(fd_);
}

std::string UdpTracker::name() const {
  return "udp " + config_.address + ":" + std::to_string(port_);
}

std::expected<int, std::string> UdpTracker::poll(sched::TimePoint now) {
  // One byte more than the format: MSG_TRUNC makes recv report the full length of a longer one.
  std::array<std::uint8_t, kTrackerDatagramBytes + 1> buf{};
  int accepted = 0;
  std::lock_guard lock(mutex_);
  // Bounded, so that a flooding sender cannot keep the task here: what is left waits for the
  // next poll (a tracker sends at most a few hundred a second).
  for (int i = 0; i < kMaxDatagramsPerPoll; ++i) {
    const ssize_t n = ::recv(fd_, buf.data(), buf.size(), MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) return accepted;
      if (errno == EINTR) continue;
      return std::unexpected(name() + ": recv: " + std::strerror(errno));
    }
    const auto full = static_cast<std::size_t>(n);
    const std::size_t kept = std::min(full, buf.size());
    if (acceptLocked({buf.data(), kept}, full, now)) ++accepted;
  }
  return accepted;
}

bool UdpTracker::accept(std::span<const std::uint8_t> bytes, std::size_t full_size,
                        sched::TimePoint arrival) {
  std::lock_guard lock(mutex_);
  return acceptLocked(bytes, full_size, arrival);
}

void UdpTracker::refuse(std::string why, std::int64_t* counter) {
  ++*counter;
  stats_.last_refusal = name() + ": datagram refused: " + std::move(why);
}

void UdpTracker::restart() {
  predictor_.clear();
  offsets_ns_.clear();
  have_last_ = false;
}

bool UdpTracker::acceptLocked(std::span<const std::uint8_t> bytes, std::size_t full_size,
                              sched::TimePoint arrival) {
  if (full_size > kTrackerDatagramBytes) {
    ++stats_.oversized;
    refuse("length " + std::to_string(full_size) + " bytes: expected " +
               std::to_string(kTrackerDatagramBytes),
           &stats_.malformed);
    return false;
  }
  // A datagram of the right size and magic but another version is a sender on another release,
  // worth its own counter (an operator can act on it); anything else is simply malformed.
  if (bytes.size() == kTrackerDatagramBytes &&
      std::equal(kTrackerMagic.begin(), kTrackerMagic.end(), bytes.begin()) &&
      bytes[4] != kTrackerFormatVersion)
    ++stats_.bad_version;
  auto d = decodeTrackerDatagram(bytes, config_.bounds);
  if (!d) {
    refuse(d.error(), &stats_.malformed);
    return false;
  }
  if (!d->sender_clock && d->timestamp_ns - sched::toNanos(arrival) > config_.max_ahead.count()) {
    refuse("field 'timestamp': value " + std::to_string(d->timestamp_ns) + " ns is " +
               std::to_string((d->timestamp_ns - sched::toNanos(arrival)) / 1000) +
               " us after its arrival: expected the unit clock (or set flag bit 0)",
           &stats_.malformed);
    return false;
  }
  if (have_last_ && d->sender_clock != sender_clock_) restart();  // another sender, another clock
  if (have_last_) {
    // Serial-number arithmetic (RFC 1982): the sequence may wrap.
    const auto step = static_cast<std::int32_t>(d->sequence - last_sequence_);
    if (step <= -kTrackerRestartGap) {
      ++stats_.restarts;
      restart();
    } else if (step <= 0) {
      refuse("field 'sequence': value " + std::to_string(d->sequence) +
                 ": expected after the last accepted, " + std::to_string(last_sequence_),
             &stats_.out_of_order);
      return false;
    } else if (d->timestamp_ns <= last_timestamp_ns_) {
      refuse("field 'timestamp': value " + std::to_string(d->timestamp_ns) +
                 " ns: expected after the last accepted, " + std::to_string(last_timestamp_ns_),
             &stats_.out_of_order);
      return false;
    } else {
      stats_.lost += step - 1;
    }
  }
  have_last_ = true;
  last_sequence_ = d->sequence;
  last_timestamp_ns_ = d->timestamp_ns;
  sender_clock_ = d->sender_clock;
  if (sender_clock_) {
    offsets_ns_.push_back(sched::toNanos(arrival) - d->timestamp_ns);
    while (static_cast<int>(offsets_ns_.size()) > config_.offset_window) offsets_ns_.pop_front();
  }
  TrackerSample s;
  s.t = sched::atNanos(d->timestamp_ns);  // in the datagram's own time domain
  s.count = datagramEyes(*d, s.eye_mm);
  predictor_.add(s);
  ++stats_.samples;
  return true;
}

std::optional<sched::Nanos> UdpTracker::offsetLocked() const {
  if (!sender_clock_ || offsets_ns_.empty()) return std::nullopt;
  return sched::Nanos(*std::min_element(offsets_ns_.begin(), offsets_ns_.end()));
}

std::optional<sched::Nanos> UdpTracker::senderClockOffset() const {
  std::lock_guard lock(mutex_);
  return offsetLocked();
}

std::expected<ViewerEyes, std::string> UdpTracker::eyeAt(sched::TimePoint display_time) {
  std::lock_guard lock(mutex_);
  // The predictor works in the datagrams' time domain; the display time is taken there and the
  // answer's measurement time brought back to the unit clock.
  const sched::Nanos offset = offsetLocked().value_or(sched::Nanos(0));
  auto e = predictor_.at(display_time - offset);
  if (!e) return std::unexpected(name() + ": no tracker sample received yet");
  e->measured_at += offset;
  if (e->stale) {
    ++stats_.stale_answers;
    if (!was_stale_) ++stats_.stale_intervals;
  }
  was_stale_ = e->stale;
  return *e;
}

TrackerStats UdpTracker::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

}  // namespace procam::unit
