#pragma once
// The tracked viewer over UDP: an external tracker (or `procam track-send`) sends one datagram
// per measurement in the format of tracker_datagram.hpp (docs/tracker.md). A non-real-time task
// calls poll(now) once per frame or so: it drains the socket without blocking, checks each
// datagram and files the good ones; eyeAt(display_time) then predicts the eyes at the display
// time (tracker_predictor.hpp), which compensates the tracker's, the network's and the
// renderer's latency together.
//
// Timestamps: version 1 carries either the unit clock (CLOCK_MONOTONIC of the unit's host, when
// the sender runs there or shares the clock), or the sender's own clock (flag bit 0). For the
// latter the receiver estimates the offset as the minimum of (arrival - timestamp) over the last
// `offset_window` datagrams (the minimum-delay filter of NTP's clock filter, Mills, RFC 5905):
// the estimate is late by the smallest network-plus-poll delay seen, so prediction then
// compensates slightly less latency than there is. Arrival is stamped with poll's `now`, so poll
// at least as often as the sender sends for a tight estimate.
//
// poll() and eyeAt() may run on different threads (a mutex; neither is on the real-time path).
#include <cstdint>
#include <deque>
#include <expected>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>

#include "firmware_host/tracker/tracker_datagram.hpp"
#include "firmware_host/tracker/tracker_predictor.hpp"
#include "firmware_host/tracker/tracker_source.hpp"

namespace procam::unit {

struct UdpTrackerConfig {
  std::string address = "127.0.0.1";  // IPv4 address to bind ("0.0.0.0": every interface)
  int port = 7800;                    // 0: any free port (tests); see UdpTracker::port()
  PredictorConfig prediction;
  TrackerBounds bounds;
  // A unit-clock timestamp later than its arrival by more than this is refused (a sender on
  // another clock that forgot flag bit 0).
  sched::Nanos max_ahead{10'000'000};
  int offset_window = 64;  // datagrams in the sender-clock offset estimate
};

// A jump back in sequence number by more than this means the sender started again (its history
// is dropped); a smaller step back is a datagram overtaken in the network.
inline constexpr std::int32_t kTrackerRestartGap = 1024;

class UdpTracker final : public TrackerSource {
 public:
  static std::expected<std::unique_ptr<UdpTracker>, std::string> open(UdpTrackerConfig config);
  ~UdpTracker() override;
  UdpTracker(const UdpTracker&) = delete;
  UdpTracker& operator=(const UdpTracker&) = delete;

  int port() const { return port_; }
  // Receives the waiting datagrams (at most 4096 a call) without blocking, stamped as arriving
  // at `now` (unit clock).
  // Returns how many were accepted; an error only when the socket itself fails.
  std::expected<int, std::string> poll(sched::TimePoint now);
  // One datagram's checks and filing: `bytes` as received, `full_size` its length on the wire
  // (larger than bytes.size() when it was truncated). True when accepted.
  bool accept(std::span<const std::uint8_t> bytes, std::size_t full_size, sched::TimePoint arrival);

  std::expected<ViewerEyes, std::string> eyeAt(sched::TimePoint display_time) override;
  TrackerStats stats() const override;
  std::string name() const override;
  // Unit clock minus sender clock, when the newest datagrams carry the sender's clock.
  std::optional<sched::Nanos> senderClockOffset() const;

 private:
  UdpTracker(UdpTrackerConfig config, int fd, int port);
  bool acceptLocked(std::span<const std::uint8_t> bytes, std::size_t full_size,
                    sched::TimePoint arrival);
  void refuse(std::string why, std::int64_t* counter);
  std::optional<sched::Nanos> offsetLocked() const;
  void restart();

  UdpTrackerConfig config_;
  int fd_ = -1;
  int port_ = 0;
  mutable std::mutex mutex_;
  ConstantVelocityPredictor predictor_;
  bool have_last_ = false;
  std::uint32_t last_sequence_ = 0;
  std::int64_t last_timestamp_ns_ = 0;
  bool sender_clock_ = false;
  std::deque<std::int64_t> offsets_ns_;  // arrival - timestamp, newest at the back
  bool was_stale_ = false;
  TrackerStats stats_;
};

}  // namespace procam::unit
