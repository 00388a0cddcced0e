#include "firmware_host/tracker/tracker_predictor.hpp"

#include <algorithm>

namespace procam::unit {

ConstantVelocityPredictor::ConstantVelocityPredictor(PredictorConfig config) : config_(config) {
  config_.max_samples = std::clamp(config_.max_samples, 1, kPredictorHistory);
}

void ConstantVelocityPredictor::add(const TrackerSample& s) {
  ring_[static_cast<std::size_t>(head_)] = s;
  head_ = (head_ + 1) % kPredictorHistory;
  size_ = std::min(size_ + 1, kPredictorHistory);
}

const TrackerSample& ConstantVelocityPredictor::fromNewest(int k) const {
  const int i = ((head_ - 1 - k) % kPredictorHistory + kPredictorHistory) % kPredictorHistory;
  return ring_[static_cast<std::size_t>(i)];
}

const TrackerSample& ConstantVelocityPredictor::newest() const {
  return fromNewest(0);
}

std::optional<ViewerEyes> ConstantVelocityPredictor::at(sched::TimePoint t) const {
  if (size_ == 0) return std::nullopt;
  const TrackerSample& last = newest();
  ViewerEyes out;
  out.eye_mm = last.eye_mm;
  out.count = last.count;
  out.measured_at = last.t;
  if (t - last.t > config_.max_lead) {
    out.stale = true;
    return out;
  }
  // The samples that take part: within the window, at most max_samples, and of the same eye
  // count as the newest (a switch between mono and stereo starts a new track).
  int n = 0;
  while (n < std::min(size_, config_.max_samples)) {
    const TrackerSample& s = fromNewest(n);
    if (s.count != last.count || last.t - s.t > config_.fit_window) break;
    ++n;
  }
  if (n < 2) return out;  // no velocity from one sample: hold
  // Times in seconds relative to the newest sample keep the sums well conditioned.
  double mean_u = 0.0;
  for (int k = 0; k < n; ++k) mean_u += static_cast<double>((fromNewest(k).t - last.t).count());
  mean_u = mean_u * 1e-9 / n;
  double suu = 0.0;
  for (int k = 0; k < n; ++k) {
    const double du = static_cast<double>((fromNewest(k).t - last.t).count()) * 1e-9 - mean_u;
    suu += du * du;
  }
  if (suu <= 0.0) return out;
  const double lead_from_mean = static_cast<double>((t - last.t).count()) * 1e-9 - mean_u;
  for (int e = 0; e < last.count; ++e) {
    cv::Vec3d mean_x(0, 0, 0);
    for (int k = 0; k < n; ++k) mean_x += fromNewest(k).eye_mm[static_cast<std::size_t>(e)];
    mean_x *= 1.0 / n;
    cv::Vec3d sux(0, 0, 0);
    for (int k = 0; k < n; ++k) {
      const TrackerSample& s = fromNewest(k);
      const double du = static_cast<double>((s.t - last.t).count()) * 1e-9 - mean_u;
      sux += (s.eye_mm[static_cast<std::size_t>(e)] - mean_x) * du;
    }
    const cv::Vec3d velocity = sux * (1.0 / suu);  // mm/s
    out.eye_mm[static_cast<std::size_t>(e)] = mean_x + velocity * lead_from_mean;
  }
  out.predicted = true;
  return out;
}

}  // namespace procam::unit
