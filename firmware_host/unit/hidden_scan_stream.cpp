#include "firmware_host/unit/hidden_scan_stream.hpp"

#include <algorithm>

namespace procam::unit {

std::expected<HiddenScanStream, std::string> HiddenScanStream::create(
    const std::vector<cv::Size>& camera_sizes, const std::vector<cv::Size>& projector_sizes,
    int code_patterns, bool references, std::int64_t cycle_frames, int depth,
    const vision::DecodeOptions& options, OnSet on_set) {
  if (cycle_frames < 1)
    return std::unexpected("hidden scan: cycle of " + std::to_string(cycle_frames) +
                           " frames: expected at least 1");
  HiddenScanStream s;
  s.projectors_ = static_cast<int>(projector_sizes.size());
  s.cycle_ = cycle_frames;
  s.on_set_ = std::move(on_set);
  for (const cv::Size& ps : projector_sizes) {
    auto set = makeUnitCodeSet(code_patterns, references, ps);
    if (!set) return std::unexpected("hidden scan: " + set.error());
    s.codes_.push_back(std::move(*set));
  }
  for (const cv::Size& cs : camera_sizes)
    for (const UnitCodeSet& set : s.codes_) {
      auto dec = vision::StreamingDecoder::create(set.spec, set.frames, cs, depth, options);
      if (!dec) return std::unexpected("hidden scan: " + dec.error());
      s.pairs_.push_back(Pair{std::move(*dec), std::vector<bool>(set.frames.size(), false)});
    }
  return s;
}

std::expected<HiddenScanStream, std::string> HiddenScanStream::forUnit(
    SimUnit& unit, const vision::DecodeOptions& options, OnSet on_set) {
  std::vector<cv::Size> cams, projs;
  int depth = CV_8U;
  for (const auto& c : unit.unit().cameras) {
    cams.emplace_back(c.width, c.height);
    if (c.pixel_format == "Y16") depth = CV_16U;
  }
  for (const auto& p : unit.unit().projectors) projs.emplace_back(p.width, p.height);
  const sched::SlotPlan& plan = unit.plan();
  return create(cams, projs, plan.code_patterns, unit.unit().plan.references,
                static_cast<std::int64_t>(plan.frames.size()), depth, options, std::move(on_set));
}

void HiddenScanStream::restart(Pair& p) {
  p.decoder.reset();
  std::fill(p.have.begin(), p.have.end(), false);
  p.first = p.last = -1;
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
  ++counters_.completed;
  const DecodedSet set{c.camera, c.projector, p.first, p.last, &result_};
  std::fill(p.have.begin(), p.have.end(), false);
  p.first = p.last = -1;
  if (on_set_) on_set_(set);
}

}  // namespace procam::unit
