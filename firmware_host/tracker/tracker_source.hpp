#pragma once
// Where the viewer's eyes are: the renderer's pass 1 draws the scene from them (Raskar et al.
// 1998, the tracked viewer). A TrackerSource answers "where will the eyes be when this frame is
// on the wall?"; the caller passes that display time on the unit clock, so no source reads a
// clock of its own (DESIGN.md: one clock, passed in). Positions are millimetres in the
// installation's world frame (unit_calibration.hpp), the same frame as the surface model.
#include <array>
#include <cstdint>
#include <expected>
#include <span>
#include <string>

#include <opencv2/core.hpp>

#include "sched/time.hpp"

namespace procam::unit {

struct ViewerEyes {
  // eye_mm[0] is the left eye (or the only one for a mono viewer), eye_mm[1] the right.
  std::array<cv::Vec3d, 2> eye_mm{};
  int count = 1;  // 1: one viewpoint (mono), 2: stereo
  // When the newest sample behind this answer was measured, on the unit clock.
  sched::TimePoint measured_at{};
  bool predicted = false;  // extrapolated from recent samples to the display time
  bool stale = false;      // newest sample too old to extrapolate from: held, not predicted

  std::span<const cv::Vec3d> eyes() const {
    return {eye_mm.data(), static_cast<std::size_t>(count)};
  }
  // The point midway between the eyes (the eye itself when mono).
  cv::Vec3d centre() const { return count == 2 ? (eye_mm[0] + eye_mm[1]) * 0.5 : eye_mm[0]; }
};

struct TrackerStats {
  std::int64_t samples = 0;       // samples accepted
  std::int64_t lost = 0;          // sequence numbers skipped: datagrams the sender sent, never seen
  std::int64_t out_of_order = 0;  // refused: sequence or timestamp not newer than the last accepted
  std::int64_t malformed = 0;     // refused: size, magic, version, kind, flags, NaN, absurd values
  std::int64_t oversized = 0;     // of the malformed: larger than the format (truncated on receive)
  std::int64_t bad_version = 0;   // of the malformed: a format version this build does not know
  std::int64_t restarts = 0;      // the sender started again (sequence jumped far back)
  std::int64_t stale_intervals = 0;  // times the answer went from fresh to stale
  std::int64_t stale_answers = 0;    // answers marked stale
  std::string last_refusal;          // why the latest refused datagram was refused ("" if none)
};

class TrackerSource {
 public:
  virtual ~TrackerSource() = default;
  // The eyes at `display_time` (unit clock). An error when the source cannot give any position
  // (nothing received yet); a stale answer is still an answer, marked stale.
  virtual std::expected<ViewerEyes, std::string> eyeAt(sched::TimePoint display_time) = 0;
  virtual TrackerStats stats() const = 0;
  // For messages and logs: "fixed", "walking viewer", "udp 127.0.0.1:7800".
  virtual std::string name() const = 0;
};

}  // namespace procam::unit
