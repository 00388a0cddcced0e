#pragma once
// Latency compensation: where will the eyes be at the display time, given the last few measured
// samples? A constant-velocity model fitted by least squares to the samples of the last
// `fit_window` (at most `max_samples`), then evaluated at the display time: the linear
// regression (first-order polynomial) predictor, the simplest of the motion-prediction methods
// Azuma and Bishop compare for head tracking ("A frequency-domain analysis of head-motion
// prediction", SIGGRAPH 1995); fitting a window rather than differencing two samples averages the
// tracker's noise. Extrapolation is bounded: with the newest sample older than `max_lead` before
// the display time the answer holds that sample and is marked stale, since a constant-velocity
// guess that far ahead is worse than standing still (a walking head turns within a few hundred ms).
//
// Error of the fit on a curved path (docs/tracker.md derives it): with acceleration a, jerk j and
// L = lead + (newest - mean sample time), uniformly spaced samples give |error| <= a L^2 / 2 +
// j L^3 / 3 to third order.
#include <array>
#include <optional>

#include "firmware_host/tracker/tracker_source.hpp"
#include "sched/time.hpp"

namespace procam::unit {

struct PredictorConfig {
  sched::Nanos fit_window{50'000'000};  // samples this much older than the newest still count
  int max_samples = 8;                  // at most this many (<= kPredictorHistory)
  sched::Nanos max_lead{100'000'000};   // predict at most this far past the newest sample
};

inline constexpr int kPredictorHistory = 16;

struct TrackerSample {
  sched::TimePoint t{};  // when measured (in whatever time domain the caller keeps consistent)
  std::array<cv::Vec3d, 2> eye_mm{};
  int count = 1;
};

class ConstantVelocityPredictor {
 public:
  explicit ConstantVelocityPredictor(PredictorConfig config = {});

  // Samples must come in increasing time order (the caller refuses the others).
  void add(const TrackerSample& s);
  void clear() { size_ = 0; }
  bool empty() const { return size_ == 0; }
  const TrackerSample& newest() const;
  const PredictorConfig& config() const { return config_; }

  // The eyes at `t` (same time domain as the samples), nullopt when empty. measured_at is the
  // newest sample's time. predicted: extrapolated along the fitted velocity; stale: the newest
  // sample is more than max_lead before t, held. One sample alone is held, not stale.
  std::optional<ViewerEyes> at(sched::TimePoint t) const;

 private:
  const TrackerSample& fromNewest(int k) const;  // k = 0 newest
  PredictorConfig config_;
  std::array<TrackerSample, kPredictorHistory> ring_{};
  int head_ = 0;  // index of the next write
  int size_ = 0;
};

}  // namespace procam::unit
