#include "firmware_host/unit/hidden_scan_stream.hpp"

#include <algorithm>
#include <cmath>

namespace procam::unit {
namespace {

// Which of a set's frames are code planes whose narrowest stripe spans at least `camera_pixels`
// camera pixels. A Gray bit b (0 least significant) has stripes 2^(b+1) code values wide (the
// top bit its two halves, 2^b each), a binary bit 2^b; a code value is `step` projector pixels.
// One camera pixel spans about the projector's extent over the camera's along the axis when the
// projector's image fills the camera's view; where it fills a part of it, a pixel spans more by
// the inverse of that part, and a plane chosen here is that much less coarse (its pixels, on an
// edge more often, are dropped for that set only).
std::vector<bool> coarsePlanes(const UnitCodeSet& set, cv::Size camera, double camera_pixels) {
  std::vector<bool> coarse(set.frames.size(), false);
  for (std::size_t i = 0; i < set.frames.size(); ++i) {
    const vision::FrameTag& t = set.frames[i];
    if (t.role != vision::FrameRole::kPattern) continue;
    const vision::AxisCode& axis = set.spec.axis(t.axis);
    const int cam_extent = t.axis == vision::Axis::kCols ? camera.width : camera.height;
    if (!axis.present || cam_extent <= 0) continue;
    const bool gray = set.spec.family() == vision::CodeFamily::kGray;
    const int shift = gray && t.bit + 1 < axis.bits ? t.bit + 1 : t.bit;
    const double stripe = axis.step * std::ldexp(1.0, shift);
    const double per_camera_pixel = static_cast<double>(axis.extent) / cam_extent;
    coarse[i] = stripe >= camera_pixels * per_camera_pixel;
  }
  return coarse;
}

}  // namespace

std::expected<HiddenScanStream, std::string> HiddenScanStream::create(
    const std::vector<cv::Size>& camera_sizes, const std::vector<cv::Size>& projector_sizes,
    int code_patterns, bool references, std::int64_t cycle_frames, int depth,
    const vision::DecodeOptions& options, OnSet on_set, const MotionOptions& motion) {
  if (cycle_frames < 1)
    return std::unexpected("hidden scan: cycle of " + std::to_string(cycle_frames) +
                           " frames: expected at least 1");
  HiddenScanStream s;
  s.projectors_ = static_cast<int>(projector_sizes.size());
  s.cycle_ = cycle_frames;
  s.on_set_ = std::move(on_set);
  s.references_ = references;
  s.motion_ = motion;
  for (const cv::Size& ps : projector_sizes) {
    auto set = makeUnitCodeSet(code_patterns, references, ps);
    if (!set) return std::unexpected("hidden scan: " + set.error());
    s.codes_.push_back(std::move(*set));
  }
  for (const cv::Size& cs : camera_sizes)
    for (const UnitCodeSet& set : s.codes_) {
      auto dec = vision::StreamingDecoder::create(set.spec, set.frames, cs, depth, options);
      if (!dec) return std::unexpected("hidden scan: " + dec.error());
      s.pairs_.push_back(Pair{std::move(*dec), std::vector<bool>(set.frames.size(), false), -1, -1,
                              Motion{}, coarsePlanes(set, cs, motion.coarse_stripe_camera_pixels)});
    }
  return s;
}

std::expected<HiddenScanStream, std::string> HiddenScanStream::forUnit(
    const PlanRunner& unit, const vision::DecodeOptions& options, OnSet on_set,
    const MotionOptions& motion) {
  std::vector<cv::Size> cams, projs;
  int depth = CV_8U;
  for (const auto& c : unit.unit().cameras) {
    cams.emplace_back(c.width, c.height);
    if (c.pixel_format == "Y16") depth = CV_16U;
  }
  for (const auto& p : unit.unit().projectors) projs.emplace_back(p.width, p.height);
  const sched::SlotPlan& plan = unit.plan();
  return create(cams, projs, plan.code_patterns, unit.unit().plan.references,
                static_cast<std::int64_t>(plan.frames.size()), depth, options, std::move(on_set),
                motion);
}

void HiddenScanStream::restart(Pair& p) {
  p.decoder.reset();
  clearSet(p);
}

void HiddenScanStream::clearSet(Pair& p) {
  std::fill(p.have.begin(), p.have.end(), false);
  p.first = p.last = -1;
  Motion& m = p.motion;  // the previous set's references stay: they are the neighbour's
  m.white = m.black = m.first = m.mask = m.changed = cv::Mat();
  m.waiting.clear();
  m.ready = false;
}

// Frames 0 and 1 of a set with references are white and black, frame 2 its first (coarsest)
// code plane (sim_unit_codes.hpp).
void HiddenScanStream::checkMotion(Pair& p, std::size_t index, const cv::Mat& image) {
  if (!references_ || !motion_.enabled) return;
  Motion& m = p.motion;
  if (index == 0)
    m.white = image.clone();
  else if (index == 1)
    m.black = image.clone();
  else if (index == 2)
    m.first = image.clone();
  else if (!m.ready)
    m.waiting.push_back({index, image.clone()});
  else
    checkCode(p, index, image);
  if (m.ready || m.white.empty() || m.black.empty() || m.first.empty()) return;
  m.ready = true;
  m.noise = estimateNoiseFromCode(m.first, m.white, m.black);
  m.mask = cv::Mat::zeros(m.white.size(), CV_8UC1);
  m.changed = cv::Mat::zeros(m.white.size(), CV_8UC1);
  if (!m.prev_white.empty())
    markReferenceChange(m.prev_white, m.prev_black, m.white, m.black, m.noise, motion_, m.changed);
  checkCode(p, 2, m.first);
  for (const Motion::Waiting& w : m.waiting) checkCode(p, w.index, w.image);
  m.waiting.clear();
}

void HiddenScanStream::checkCode(Pair& p, std::size_t index, const cv::Mat& image) {
  Motion& m = p.motion;
  markOutsideReferences(image, m.white, m.black, m.noise, motion_, m.mask);
  if (index < p.coarse.size() && p.coarse[index])
    markBetweenReferences(image, m.white, m.black, m.changed, m.noise, motion_, m.mask);
}

bool HiddenScanStream::finishMotion(Pair& p) {
  Motion& m = p.motion;
  if (!references_ || !motion_.enabled || !m.ready) return true;
  const auto decoded = static_cast<std::size_t>(cv::countNonZero(result_.mask));
  const std::size_t dropped = applyMotionMask(m.mask, result_);
  const bool first = m.prev_white.empty();
  m.prev_white = m.white;
  m.prev_black = m.black;
  if (decoded > 0 && static_cast<double>(dropped) > motion_.reject_fraction * decoded) {
    ++counters_.motion_rejected;
    return false;
  }
  ++counters_.motion_checked;
  if (first) ++counters_.without_neighbour;
  counters_.motion_masked += dropped;
  if (!m.changed.empty() && !result_.mask.empty()) {  // what survived the mask is accepted
    cv::Mat kept;
    cv::bitwise_and(m.changed, result_.mask, kept);
    counters_.motion_changes_accepted += static_cast<std::uint64_t>(cv::countNonZero(kept));
  }
  return true;
}

void HiddenScanStream::consume(const MatchedCapture& c) {
  if (!c.valid) {
    ++counters_.rejected;
    return;
  }
  const int ncams = projectors_ > 0 ? static_cast<int>(pairs_.size()) / projectors_ : 0;
  if (c.camera < 0 || c.camera >= ncams || c.projector < 0 || c.projector >= projectors_ ||
      c.image.empty()) {
    ++counters_.ignored;
    return;
  }
  const UnitCodeSet& codes = codes_[static_cast<std::size_t>(c.projector)];
  const auto tag = codes.tagOf(c.role, c.pattern);
  if (!tag) {
    ++counters_.ignored;
    return;
  }
  const auto it = std::find(codes.frames.begin(), codes.frames.end(), *tag);
  if (it == codes.frames.end()) {  // a complement the layout does not capture
    ++counters_.ignored;
    return;
  }
  const auto index = static_cast<std::size_t>(it - codes.frames.begin());
  Pair& p = pairs_[static_cast<std::size_t>(c.camera * projectors_ + c.projector)];
  if (p.first >= 0 && (p.have[index] || c.frame - p.first >= cycle_ || c.frame < p.last)) {
    ++counters_.restarted;
    restart(p);
  }
  if (auto r = p.decoder.add(index, c.image); !r) {
    ++counters_.errors;
    last_error_ = r.error();
    restart(p);
    return;
  }
  ++counters_.accepted;
  checkMotion(p, index, c.image);
  p.have[index] = true;
  if (p.first < 0) p.first = c.frame;
  p.last = c.frame;
  if (!p.decoder.complete()) return;
  if (auto r = p.decoder.finish(result_); !r) {
    ++counters_.errors;
    last_error_ = r.error();
    restart(p);
    return;
  }
  const bool hand_on = finishMotion(p);
  const DecodedSet set{c.camera, c.projector, p.first, p.last, &result_};
  clearSet(p);  // the decoder starts the next set by itself
  if (!hand_on) return;
  ++counters_.completed;
  if (on_set_) on_set_(set);
}

}  // namespace procam::unit
