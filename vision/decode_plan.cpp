#include "vision/decode_plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace procam::vision::detail {

namespace {

const char* decisionName(BitDecision d) {
  switch (d) {
    case BitDecision::kAuto:
      return "auto";
    case BitDecision::kComplement:
      return "complement";
    case BitDecision::kThreshold:
      return "threshold";
    case BitDecision::kBoth:
      return "both";
  }
  return "?";
}

}  // namespace

std::expected<DecodePlan, std::string> DecodePlan::make(const CodeSpec& spec,
                                                        std::vector<FrameTag> frames,
                                                        const DecodeOptions& options) {
  DecodePlan plan{spec, std::move(frames), options, {}, -1, -1, false};
  for (std::size_t i = 0; i < plan.frames.size(); ++i) {
    const FrameTag& f = plan.frames[i];
    const int index = static_cast<int>(i);
    auto twice = [&](const char* what) {
      return std::unexpected("decode: frame " + std::to_string(i) + " is a second " + what +
                             ", expected each frame once");
    };
    switch (f.role) {
      case FrameRole::kWhite:
        if (plan.white >= 0) return twice("white");
        plan.white = index;
        continue;
      case FrameRole::kBlack:
        if (plan.black >= 0) return twice("black");
        plan.black = index;
        continue;
      case FrameRole::kSkip:
        continue;
      case FrameRole::kPattern:
      case FrameRole::kComplement:
        break;
    }
    const AxisCode& code = spec.axis(f.axis);
    if (!code.present || f.bit < 0 || f.bit >= code.bits)
      return std::unexpected("decode: frame " + std::to_string(i) + " (" + frameName(f) +
                             ") is not a bit of the code, expected " + axisName(f.axis) +
                             " bits 0 to " + std::to_string(code.bits - 1));
    BitSource& b = plan.bits[static_cast<int>(f.axis)][static_cast<std::size_t>(f.bit)];
    int& slot = f.role == FrameRole::kPattern ? b.pattern : b.complement;
    if (slot >= 0) return twice(frameName(f).c_str());
    slot = index;
  }
  if ((plan.white >= 0) != (plan.black >= 0))
    return std::unexpected(std::string("decode: the layout has ") +
                           (plan.white >= 0 ? "white but no black" : "black but no white") +
                           ", expected both references or neither");
  const bool refs = plan.white >= 0;
  for (const Axis axis : {Axis::kCols, Axis::kRows}) {
    const AxisCode& code = spec.axis(axis);
    if (!code.present) continue;
    for (int bit = 0; bit < code.bits; ++bit) {
      BitSource& b = plan.bits[static_cast<int>(axis)][static_cast<std::size_t>(bit)];
      const std::string name = frameName({FrameRole::kPattern, axis, bit});
      if (b.pattern < 0)
        return std::unexpected("decode: the layout has no frame for " + name + ", expected all " +
                               std::to_string(code.bits) + " " + axisName(axis) + " bits");
      BitDecision d = options.decision;
      if (d == BitDecision::kAuto)
        d = b.complement >= 0 ? BitDecision::kComplement : BitDecision::kThreshold;
      const bool needs_complement = d == BitDecision::kComplement || d == BitDecision::kBoth;
      const bool needs_refs = d == BitDecision::kThreshold || d == BitDecision::kBoth;
      if ((needs_complement && b.complement < 0) || (needs_refs && !refs))
        return std::unexpected(
            std::string("decode: decision '") + decisionName(d) + "' for " + name + " needs " +
            (needs_complement && b.complement < 0 ? "its complement" : "white and black") +
            ", which the layout does not have");
      b.decision = d;
      plan.need_sum = plan.need_sum || needs_refs;
    }
  }
  return plan;
}

int DecodePlan::codePlanes(Axis a) const {
  const AxisCode& code = spec.axis(a);
  return code.present ? (code.bits > 8 ? 2 : 1) : 0;
}

template <class T>
StatePlanes<T> offsetBy(const StatePlanes<T>& s, std::size_t off) {
  StatePlanes<T> o = s;
  if (o.range) o.range += off;
  if (o.sum) o.sum += off;
  o.margin += off;
  for (auto& axis : o.code)
    for (auto& p : axis)
      if (p) p += off;
  return o;
}

template <class T>
void clearState(const StatePlanes<T>& s, std::size_t n) {
  std::fill_n(s.margin, n, std::numeric_limits<T>::max());
  for (const auto& axis : s.code)
    for (auto* p : axis)
      if (p) std::fill_n(p, n, std::uint8_t{0});
}

template <class T>
void applyBit(const DecodePlan& plan, const StatePlanes<T>& s, Axis axis, int bit, const T* pattern,
              const T* complement, std::size_t n) {
  const auto a = static_cast<std::size_t>(axis);
  const BitSource& src = plan.bits[a][static_cast<std::size_t>(bit)];
  std::uint8_t* code = s.code[a][static_cast<std::size_t>(bit >> 3)];
  const int shift = bit & 7;
  switch (src.decision) {
    case BitDecision::kAuto:
    case BitDecision::kComplement:
      kernels::pairBit(pattern, complement, s.margin, code, shift, n);
      break;
    case BitDecision::kThreshold:
      kernels::thresholdBit(pattern, s.sum, s.margin, code, shift, n);
      break;
    case BitDecision::kBoth:
      kernels::bothBit(pattern, complement, s.sum, s.margin, code, shift, n);
      break;
  }
}

template <class T>
void applyReferences(const StatePlanes<T>& s, const T* white, const T* black, std::size_t n) {
  kernels::references(white, black, s.range, s.sum, n);
}

void FinishScratch::reserve(std::size_t n) {
  const std::size_t b = std::min(n, kFinishBlock);
  valid.resize(b);
  for (auto& v : value) v.resize(b);
}

namespace {

// The options' thresholds in the samples' own levels.
kernels::ValidityParams validityParams(const DecodeOptions& o, float full_scale) {
  kernels::ValidityParams vp;
  vp.min_margin = static_cast<std::uint32_t>(std::ceil(std::max(0.0, o.min_margin)));
  vp.min_range =
      o.shadow_threshold < 0 ? 0u : static_cast<std::uint32_t>(std::floor(o.shadow_threshold)) + 1u;
  vp.relative = static_cast<float>(std::max(0.0, o.min_relative_margin));
  vp.full_scale = full_scale;
  return vp;
}

std::uint32_t wordMask(const AxisCode& code) {
  return (1u << code.bits) - 1u;
}

}  // namespace

bool vectorFinish(const DecodePlan& plan) {
  return validityParams(plan.options, 255.0f).relative == 0.0f;
}

simd::FinishConsts finishConsts(const DecodePlan& plan) {
  const kernels::ValidityParams vp = validityParams(plan.options, 255.0f);
  simd::FinishConsts k;
  k.refs = plan.hasReferences();
  // Thresholds above 255 can never be met by 8-bit samples: nothing is valid then.
  const bool never = vp.min_margin > 255 || (k.refs && vp.min_range > 255);
  k.min_margin = cv::v_setall_u8(static_cast<std::uint8_t>(std::min(vp.min_margin, 255u)));
  k.min_range = cv::v_setall_u8(static_cast<std::uint8_t>(std::min(vp.min_range, 255u)));
  k.enabled = cv::v_setall_u8(never ? 0 : 0xFF);
  k.inv_full_scale = cv::v_setall_f32(1.0f / vp.full_scale);
  for (const Axis axis : {Axis::kCols, Axis::kRows}) {
    const AxisCode& code = plan.spec.axis(axis);
    simd::AxisConsts& a = k.axis[static_cast<std::size_t>(axis)];
    a.present = code.present;
    if (!code.present) continue;
    a.gray = plan.spec.family() == CodeFamily::kGray;
    a.check_range = code.first_code > 0 || code.last_code < wordMask(code);
    a.word_mask = cv::v_setall_u16(static_cast<std::uint16_t>(wordMask(code)));
    a.first = cv::v_setall_u16(static_cast<std::uint16_t>(code.first_code));
    a.last = cv::v_setall_u16(static_cast<std::uint16_t>(code.last_code));
    a.scale = cv::v_setall_f32(static_cast<float>(code.step));
    a.bias = cv::v_setall_f32(static_cast<float>(code.centreOf(0.0)));
  }
  return k;
}

namespace {

// The 8-bit finish in vectors; the last vector overlaps the one before when n is not a multiple
// of 16 (the finish only writes outputs, so a pixel computed twice gets the same values).
void finishVectors(const DecodePlan& plan, const StatePlanes<std::uint8_t>& s, const OutputRun& out,
                   std::size_t n) {
  const simd::FinishConsts k = finishConsts(plan);
  const cv::v_uint8x16 zero = cv::v_setzero_u8();
  const std::size_t lanes = simd::kLanes;
  for (std::size_t i = 0;; i += lanes) {
    i = std::min(i, n - lanes);
    simd::AxisZeros z[2];
    for (std::size_t a = 0; a < kAxisCount; ++a) {
      z[a].lo = s.code[a][0] ? cv::v_load(s.code[a][0] + i) : zero;
      z[a].hi = s.code[a][1] ? cv::v_load(s.code[a][1] + i) : zero;
    }
    simd::finishVector(k, cv::v_load(s.margin + i), s.range ? cv::v_load(s.range + i) : zero, z,
                       out.col ? out.col + i : nullptr, out.row ? out.row + i : nullptr,
                       out.mask + i, out.confidence + i);
    if (i + lanes >= n) break;
  }
}

}  // namespace

template <class T>
void finishRun(const DecodePlan& plan, const StatePlanes<T>& s, const OutputRun& out,
               FinishScratch& scratch, std::size_t n) {
  if constexpr (sizeof(T) == 1) {
    if (n >= simd::kLanes && vectorFinish(plan)) {
      finishVectors(plan, s, out, n);
      return;
    }
  }
  const kernels::ValidityParams vp =
      validityParams(plan.options, static_cast<float>(std::numeric_limits<T>::max()));
  if (scratch.valid.size() < std::min(n, kFinishBlock)) scratch.reserve(n);
  std::uint8_t* valid = scratch.valid.data();
  for (std::size_t off = 0; off < n; off += kFinishBlock) {
    const std::size_t len = std::min(kFinishBlock, n - off);
    const StatePlanes<T> b = offsetBy(s, off);
    kernels::validity(b.margin, b.range, vp, valid, out.confidence + off, len);
    for (const Axis axis : {Axis::kCols, Axis::kRows}) {
      const AxisCode& code = plan.spec.axis(axis);
      if (!code.present) continue;
      const auto a = static_cast<std::size_t>(axis);
      kernels::AxisParams ap{plan.spec.family() == CodeFamily::kGray, code.first_code,
                             code.last_code, wordMask(code)};
      kernels::axisValues(b.code[a][0], b.code[a][1], ap, scratch.value[a].data(), valid, len);
    }
    for (const Axis axis : {Axis::kCols, Axis::kRows}) {
      const AxisCode& code = plan.spec.axis(axis);
      if (!code.present) continue;
      kernels::coordinates(scratch.value[static_cast<std::size_t>(axis)].data(), valid,
                           static_cast<float>(code.step), static_cast<float>(code.centreOf(0.0)),
                           (axis == Axis::kCols ? out.col : out.row) + off, len);
    }
    kernels::maskFromValid(valid, out.mask + off, len);
  }
}

void prepareResult(const DecodePlan& plan, cv::Size size, DecodeResult& out) {
  if (plan.spec.axis(Axis::kCols).present) {
    out.col.create(size, CV_32F);
  } else {
    out.col.release();
  }
  if (plan.spec.axis(Axis::kRows).present) {
    out.row.create(size, CV_32F);
  } else {
    out.row.release();
  }
  out.mask.create(size, CV_8U);
  out.confidence.create(size, CV_32F);
}

#define PROCAM_DECODE_PLAN(T)                                                               \
  template StatePlanes<T> offsetBy<T>(const StatePlanes<T>&, std::size_t);                  \
  template void clearState<T>(const StatePlanes<T>&, std::size_t);                          \
  template void applyBit<T>(const DecodePlan&, const StatePlanes<T>&, Axis, int, const T*,  \
                            const T*, std::size_t);                                         \
  template void applyReferences<T>(const StatePlanes<T>&, const T*, const T*, std::size_t); \
  template void finishRun<T>(const DecodePlan&, const StatePlanes<T>&, const OutputRun&,    \
                             FinishScratch&, std::size_t);
PROCAM_DECODE_PLAN(std::uint8_t)
PROCAM_DECODE_PLAN(std::uint16_t)
#undef PROCAM_DECODE_PLAN

}  // namespace procam::vision::detail
