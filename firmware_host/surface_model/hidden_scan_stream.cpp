#include "firmware_host/surface_model/hidden_scan_stream.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace procam::unit {
namespace {

// Per decoder frame of a projector's set: the code planes' stripe edges (motion_mask.hpp).
template <typename PlaneEdges>
std::vector<PlaneEdges> planeEdges(const UnitCodeSet& set) {
  std::vector<PlaneEdges> edges(set.frames.size());
  for (int p = 0; p < static_cast<int>(set.patterns.size()); ++p) {
    const auto tag = set.tagOf(sched::SlotRole::Pattern, p);
    if (!tag) continue;
    const auto it = std::find(set.frames.begin(), set.frames.end(), *tag);
    if (it == set.frames.end()) continue;
    PlaneEdges& e = edges[static_cast<std::size_t>(it - set.frames.begin())];
    e.axis = tag->axis;
    e.distance = vision::stripeEdgeDistance(set.patterns[static_cast<std::size_t>(p)], tag->axis);
  }
  return edges;
}

}  // namespace

std::expected<HiddenScanStream, std::string> HiddenScanStream::create(
    const std::vector<cv::Size>& camera_sizes, const std::vector<cv::Size>& projector_sizes,
    int code_patterns, bool references, std::int64_t cycle_frames, int depth,
    const vision::DecodeOptions& options, OnSet on_set, const vision::MotionOptions& motion) {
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
    s.edges_.push_back(planeEdges<PlaneEdges>(*set));
    s.codes_.push_back(std::move(*set));
  }
  for (const cv::Size& cs : camera_sizes)
    for (const UnitCodeSet& set : s.codes_) {
      auto dec = vision::StreamingDecoder::create(set.spec, set.frames, cs, depth, options);
      if (!dec) return std::unexpected("hidden scan: " + dec.error());
      s.pairs_.push_back(
          Pair{std::move(*dec), std::vector<bool>(set.frames.size(), false), -1, -1, Motion{}});
    }
  return s;
}

std::expected<HiddenScanStream, std::string> HiddenScanStream::forUnit(
    const PlanRunner& unit, const vision::DecodeOptions& options, OnSet on_set,
    const vision::MotionOptions& motion) {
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
  m.kept.clear();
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
  m.noise = vision::estimateNoiseFromCode(m.first, m.white, m.black);
  m.mask = cv::Mat::zeros(m.white.size(), CV_8UC1);
  m.changed = cv::Mat::zeros(m.white.size(), CV_8UC1);
  if (!m.prev_white.empty())
    vision::markReferenceChange(m.prev_white, m.prev_black, m.white, m.black, m.noise, motion_,
                                m.changed);
  checkCode(p, 2, m.first);
  for (const Motion::Waiting& w : m.waiting) checkCode(p, w.index, w.image);
  m.waiting.clear();
}

void HiddenScanStream::checkCode(Pair& p, std::size_t index, const cv::Mat& image) {
  Motion& m = p.motion;
  vision::markOutsideReferences(image, m.white, m.black, m.noise, motion_, m.mask);
  // The changed pixels' test needs the set's decoded codes: keep the capture until they are in.
  if (cv::countNonZero(m.changed) > 0) m.kept.push_back({index, image.clone()});
}

bool HiddenScanStream::finishMotion(Pair& p, int projector) {
  Motion& m = p.motion;
  if (!references_ || !motion_.enabled || !m.ready) return true;
  const auto decoded = static_cast<std::size_t>(cv::countNonZero(result_.mask));
  if (!m.kept.empty()) {
    // Only the changed pixels are tested: their footprints alone, and every kept capture
    // within the rectangle around them (the footprint looks at neighbours, so it is taken on
    // the whole map).
    const double cap = motion_.max_footprint_projector_pixels;
    const cv::Mat foot_col = vision::codeFootprint(result_.col, cap, m.changed);
    const cv::Mat foot_row =
        result_.row.empty() ? cv::Mat() : vision::codeFootprint(result_.row, cap, m.changed);
    const cv::Rect box = cv::boundingRect(m.changed);
    const auto& edges = edges_[static_cast<std::size_t>(projector)];
    cv::Mat mask_box = m.mask(box);
    for (const Motion::Waiting& k : m.kept) {
      const PlaneEdges& e = edges[k.index];
      const bool cols = e.axis == vision::Axis::kCols;
      if (e.distance.empty() || (!cols && result_.row.empty())) continue;
      vision::markBetweenAwayFromEdges(k.image(box), m.white(box), m.black(box), m.changed(box),
                                       (cols ? result_.col : result_.row)(box),
                                       (cols ? foot_col : foot_row)(box), e.distance, m.noise,
                                       motion_, mask_box);
    }
    m.kept.clear();
  }
  const std::size_t dropped = vision::applyMotionMask(m.mask, result_);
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
  // A set is one pass of the plan, from its first frame on: one begun mid-pass (at the start of
  // a run, or after a lost capture) would be completed by the next pass, a cycle later, and a
  // change in between would leave it codes of both surfaces (the desk's sets in procamd's job
  // straddled every cycle so, and the moved board was modelled a second cycle late).
  if (p.first < 0 && index != 0) {
    ++counters_.unaligned;
    return;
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
  const bool hand_on = finishMotion(p, c.projector);
  const DecodedSet set{c.camera, c.projector, p.first, p.last, &result_};
  clearSet(p);  // the decoder starts the next set by itself
  if (!hand_on) return;
  ++counters_.completed;
  if (on_set_) on_set_(set);
}

}  // namespace procam::unit
