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
      s.pairs_.emplace_back(std::move(*dec), set.frames.size());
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
  // The given-up set's queued steps (its noise) would read what clearSet lets go.
  const auto pair = static_cast<std::size_t>(&p - pairs_.data());
  std::erase_if(steps_, [pair](const Step& st) { return st.pair == pair; });
  p.decoder.reset();
  clearSet(p);
}

void HiddenScanStream::clearSet(Pair& p) {
  std::fill(p.have.begin(), p.have.end(), false);
  p.first = p.last = -1;
  Motion& m = p.motion;  // the previous set's references stay: they are the neighbour's
  m.white = m.black = m.first = m.mask = m.changed = cv::Mat();
  m.any_changed = false;
  m.waiting.clear();
  m.kept.clear();
  m.ready = false;
  p.noise_queued = false;
  p.completing = false;
}

// Frames 0 and 1 of a set with references are white and black, frame 2 its first (coarsest)
// code plane (sim_unit_codes.hpp). Code captures that come before the noise is measured wait.
void HiddenScanStream::checkMotion(std::size_t pair, std::size_t index, const cv::Mat& image) {
  if (!references_ || !motion_.enabled) return;
  Pair& p = pairs_[pair];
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
  if (p.noise_queued || m.white.empty() || m.black.empty() || m.first.empty()) return;
  p.noise_queued = true;
  steps_.push_back({StepKind::Noise, pair});
}

void HiddenScanStream::checkCode(Pair& p, std::size_t index, const cv::Mat& image) {
  Motion& m = p.motion;
  vision::markOutsideReferences(image, m.white, m.black, m.noise, motion_, m.mask);
  // The changed pixels' test needs the set's decoded codes: keep the capture until they are in.
  if (m.any_changed) m.kept.push_back({index, image.clone()});
}

std::vector<HiddenScanStream::Step> HiddenScanStream::motionSteps(std::size_t pair) {
  const Pair& p = pairs_[pair];
  std::vector<Step> next;
  if (references_ && motion_.enabled && p.motion.ready && !p.motion.kept.empty()) {
    next.push_back({StepKind::Footprint, pair});
    for (std::size_t k = 0; k < p.motion.kept.size(); ++k)
      next.push_back({StepKind::Kept, pair, k});
  }
  next.push_back({StepKind::HandOn, pair});
  return next;
}

void HiddenScanStream::runStep(const Step& step) {
  Pair& p = pairs_[step.pair];
  Motion& m = p.motion;
  std::vector<Step> next;
  switch (step.kind) {
    case StepKind::Noise:
      m.noise = vision::estimateNoiseFromCode(m.first, m.white, m.black);
      next.push_back({StepKind::Change, step.pair});
      break;
    case StepKind::Change:
      // From here on code captures are tested as they come; those that came before wait for
      // their own steps (the masks are unions: the order does not matter).
      m.ready = true;
      m.mask = cv::Mat::zeros(m.white.size(), CV_8UC1);
      m.changed = cv::Mat::zeros(m.white.size(), CV_8UC1);
      if (!m.prev_white.empty())
        vision::markReferenceChange(m.prev_white, m.prev_black, m.white, m.black, m.noise, motion_,
                                    m.changed);
      m.any_changed = cv::countNonZero(m.changed) > 0;
      next.push_back({StepKind::Check, step.pair, kFirstPlane});
      for (std::size_t w = 0; w < m.waiting.size(); ++w)
        next.push_back({StepKind::Check, step.pair, w});
      break;
    case StepKind::Check:
      if (step.item == kFirstPlane)
        checkCode(p, 2, m.first);
      else
        checkCode(p, m.waiting[step.item].index, m.waiting[step.item].image);
      break;
    case StepKind::Finish:
      if (auto r = p.decoder.finish(p.result); !r) {
        ++counters_.errors;
        last_error_ = r.error();
        restart(p);
        break;
      }
      next = motionSteps(step.pair);
      break;
    case StepKind::Footprint: {
      // Only the changed pixels' footprints (the footprint looks at neighbours, so it is taken
      // on the whole map).
      const double cap = motion_.max_footprint_projector_pixels;
      p.foot_col = vision::codeFootprint(p.result.col, cap, m.changed);
      p.foot_row =
          p.result.row.empty() ? cv::Mat() : vision::codeFootprint(p.result.row, cap, m.changed);
      p.changed_box = cv::boundingRect(m.changed);
      break;
    }
    case StepKind::Kept: {
      // Every kept capture within the rectangle around the changed pixels.
      const Motion::Waiting& k = m.kept[step.item];
      const PlaneEdges& e = edges_[pairProjector(step.pair)][k.index];
      const bool cols = e.axis == vision::Axis::kCols;
      if (e.distance.empty() || (!cols && p.result.row.empty())) break;
      const cv::Rect& box = p.changed_box;
      cv::Mat mask_box = m.mask(box);
      vision::markBetweenAwayFromEdges(k.image(box), m.white(box), m.black(box), m.changed(box),
                                       (cols ? p.result.col : p.result.row)(box),
                                       (cols ? p.foot_col : p.foot_row)(box), e.distance, m.noise,
                                       motion_, mask_box);
      break;
    }
    case StepKind::HandOn:
      handOn(step.pair);
      break;
  }
  steps_.insert(steps_.begin(), next.begin(), next.end());
}

bool HiddenScanStream::applyMotion(Pair& p) {
  Motion& m = p.motion;
  if (!references_ || !motion_.enabled || !m.ready) return true;
  const auto decoded = static_cast<std::size_t>(cv::countNonZero(p.result.mask));
  m.kept.clear();
  const std::size_t dropped = vision::applyMotionMask(m.mask, p.result);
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
  if (!m.changed.empty() && !p.result.mask.empty()) {  // what survived the mask is accepted
    cv::Mat kept;
    cv::bitwise_and(m.changed, p.result.mask, kept);
    counters_.motion_changes_accepted += static_cast<std::uint64_t>(cv::countNonZero(kept));
  }
  return true;
}

void HiddenScanStream::handOn(std::size_t pair) {
  Pair& p = pairs_[pair];
  const bool hand_on = applyMotion(p);
  const DecodedSet set{static_cast<int>(pairCamera(pair)), static_cast<int>(pairProjector(pair)),
                       p.first, p.last, &p.result};
  clearSet(p);  // the decoder started the next set when it finished this one
  if (!hand_on) return;
  ++counters_.completed;
  if (on_set_) on_set_(set);
}

void HiddenScanStream::runFrontStep() {
  const Step step = steps_.front();
  steps_.pop_front();
  runStep(step);
}

void HiddenScanStream::runStepsOf(std::size_t pair) {
  // A step's next steps go to the front, so the first of the pair's is always the one to run.
  for (;;) {
    const auto it = std::find_if(steps_.begin(), steps_.end(),
                                 [pair](const Step& st) { return st.pair == pair; });
    if (it == steps_.end()) return;
    const Step step = *it;
    steps_.erase(it);
    runStep(step);
  }
}

void HiddenScanStream::runQueued(const sched::Clock& clock, sched::TimePoint until) {
  while (!steps_.empty()) {
    const sched::TimePoint now = clock.now();
    const auto kind = static_cast<std::size_t>(steps_.front().kind);
    // A step that does not fit what is left waits for the next run, but not for ever: one
    // dearer than any run's leftover would otherwise wait until its pair's next set forces it.
    const bool fits = now + step_cost_[kind] <= until;
    if (now >= until || (!fits && waited_runs_ < kMostRunsWaited)) {
      ++waited_runs_;
      return;
    }
    waited_runs_ = 0;
    runFrontStep();
    step_cost_[kind] = clock.now() - now;
  }
}

void HiddenScanStream::runQueued() {
  while (!steps_.empty()) runFrontStep();
}

void HiddenScanStream::consume(const MatchedCapture& c) {
  accept(c);
  runQueued();
}

void HiddenScanStream::accept(const MatchedCapture& c) {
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
  const auto pair = static_cast<std::size_t>(c.camera * projectors_ + c.projector);
  Pair& p = pairs_[pair];
  // The previous set's completion first: its decoder, its references (the neighbour's).
  if (p.completing) runStepsOf(pair);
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
  checkMotion(pair, index, c.image);
  p.have[index] = true;
  if (p.first < 0) p.first = c.frame;
  p.last = c.frame;
  if (!p.decoder.complete()) return;
  p.completing = true;
  steps_.push_back({StepKind::Finish, pair});
}

}  // namespace procam::unit
