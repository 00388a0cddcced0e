#pragma once
// The 8-bit decoder's per-pixel steps on 16 pixels at a time, in OpenCV's universal intrinsics
// (128-bit vectors: SSE2 on x86-64, NEON on ARM, a C++ emulation elsewhere; no -march). The
// streaming kernels run them over the whole image's state planes, the batch decoder
// (decode_fused.hpp) over one row's state in L1: a pixel gets the same bits either way.
//
// Code words are kept as their zero bits: a bit is set where pattern <= complement. That is the
// comparison's own mask (saturating pattern - complement == 0), so a bit costs one AND and one
// OR, no inversion; the finish turns the zero bits into the word with one XOR.
#include <cstdint>

#include <opencv2/core/hal/intrin.hpp>

namespace procam::vision::simd {

inline constexpr int kLanes = 16;  // 8-bit pixels a vector

// One bit of 16 pixels from a pattern and its complement: margin = min(margin, |p - c|), and
// `bit` (the bit's value in its byte, in every lane) is ORed into `zeros` where p <= c.
inline void pairStep(const cv::v_uint8x16& pattern, const cv::v_uint8x16& complement,
                     const cv::v_uint8x16& bit, cv::v_uint8x16& margin, cv::v_uint8x16& zeros) {
  const cv::v_uint8x16 pc = pattern - complement;  // saturating: 0 where pattern <= complement
  const cv::v_uint8x16 cp = complement - pattern;
  margin = cv::v_min(margin, pc | cp);
  zeros = zeros | (bit & (pc == cv::v_setzero_u8()));
}

// Everything the finish of one axis needs, in vector form (built once per run, not per pixel).
struct AxisConsts {
  bool present = false;
  bool gray = true;
  bool check_range = true;      // false when every word names a stripe (no compare needed)
  cv::v_uint16x8 word_mask;     // (1 << bits) - 1
  cv::v_uint16x8 first, last;   // values that name a stripe on the projector
  cv::v_float32x4 scale, bias;  // coordinate = scale * value + bias
};

struct FinishConsts {
  bool refs = false;               // range (white - black) is known
  cv::v_uint8x16 min_margin;       // every bit's margin must reach this
  cv::v_uint8x16 min_range;        // white - black must reach this (references only)
  cv::v_uint8x16 enabled;          // 0 when a threshold can never be met, else all ones
  cv::v_float32x4 inv_full_scale;  // confidence scale without references
  AxisConsts axis[2];
};

// The zero bits of one axis's words: low and high byte (high is 0 for words of <= 8 bits).
struct AxisZeros {
  cv::v_uint8x16 lo, hi;
};

namespace detail {

inline void toFloats(const cv::v_uint8x16& v, cv::v_float32x4 (&f)[4]) {
  cv::v_uint16x8 h[2];
  cv::v_expand(v, h[0], h[1]);
  for (int i = 0; i < 2; ++i) {
    cv::v_uint32x4 a, b;
    cv::v_expand(h[i], a, b);
    f[2 * i] = cv::v_cvt_f32(cv::v_reinterpret_as_s32(a));
    f[2 * i + 1] = cv::v_cvt_f32(cv::v_reinterpret_as_s32(b));
  }
}

// The word's value from its zero bits (Gray decoded by prefix XOR, Gray 1953), and all ones
// where it names a stripe.
inline cv::v_uint16x8 axisValue(const AxisConsts& a, const cv::v_uint16x8& lo,
                                const cv::v_uint16x8& hi, cv::v_uint16x8& ok) {
  // Only the word's own bits are ever set in the zero planes, so XOR with the mask inverts them.
  cv::v_uint16x8 g = (lo | (hi << 8)) ^ a.word_mask;
  if (a.gray) {
    g = g ^ (g >> 1);
    g = g ^ (g >> 2);
    g = g ^ (g >> 4);
    g = g ^ (g >> 8);
  }
  if (a.check_range) {
    // first <= g <= last as two saturating differences that must both be 0.
    const cv::v_uint16x8 zero = cv::v_setzero_u16();
    ok = ((g - a.last) | (a.first - g)) == zero;
  } else {
    ok = cv::v_setall_u16(0xFFFF);
  }
  return g;
}

}  // namespace detail

// Validity, confidence, both coordinates and the mask of 16 pixels from their state; `range` is
// ignored without references, `col`/`row` may be null for an absent axis. Branches only on the
// constants (the same for every pixel of the run).
inline void finishVector(const FinishConsts& k, const cv::v_uint8x16& margin,
                         const cv::v_uint8x16& range, const AxisZeros (&zeros)[2], float* col,
                         float* row, std::uint8_t* mask, float* confidence) {
  using namespace cv;
  const v_uint8x16 zero = v_setzero_u8();
  // margin >= min_margin as a saturating difference that is 0.
  v_uint8x16 valid = ((k.min_margin - margin) == zero) & k.enabled;
  v_float32x4 conf[4];
  if (k.refs) {
    valid = valid & ((k.min_range - range) == zero);
    // min(margin, range) / range, 0 where range is 0 (the divisor is then 1).
    v_float32x4 num[4], den[4];
    detail::toFloats(v_min(margin, range), num);
    detail::toFloats(v_max(range, v_setall_u8(1)), den);
    for (int i = 0; i < 4; ++i) conf[i] = num[i] / den[i];
  } else {
    detail::toFloats(margin, conf);
    for (int i = 0; i < 4; ++i) conf[i] = conf[i] * k.inv_full_scale;
  }
  for (int i = 0; i < 4; ++i) v_store(confidence + 4 * i, conf[i]);

  // Initialised so that GCC sees an absent axis's values defined (it never reads them).
  const v_uint16x8 zero16 = v_setzero_u16();
  v_uint16x8 value[2][2] = {{zero16, zero16}, {zero16, zero16}};
  for (int a = 0; a < 2; ++a) {
    if (!k.axis[a].present) continue;
    v_uint16x8 lo[2], hi[2], ok[2];
    v_expand(zeros[a].lo, lo[0], lo[1]);
    v_expand(zeros[a].hi, hi[0], hi[1]);
    for (int h = 0; h < 2; ++h) value[a][h] = detail::axisValue(k.axis[a], lo[h], hi[h], ok[h]);
    // 0xFFFF packs to 0xFF with signed saturation (-1 stays -1).
    valid = valid &
            v_reinterpret_as_u8(v_pack(v_reinterpret_as_s16(ok[0]), v_reinterpret_as_s16(ok[1])));
  }
  v_store(mask, valid);

  // Per 32-bit lane: keep (all ones where valid) and the canonical quiet NaN where not.
  v_int16x8 s[2];
  v_expand(v_reinterpret_as_s8(valid), s[0], s[1]);
  v_float32x4 keep[4], nan[4];
  const v_float32x4 qnan = v_reinterpret_as_f32(v_setall_u32(0x7FC00000u));
  for (int h = 0; h < 2; ++h) {
    v_int32x4 a, b;
    v_expand(s[h], a, b);
    keep[2 * h] = v_reinterpret_as_f32(a);
    keep[2 * h + 1] = v_reinterpret_as_f32(b);
  }
  for (int i = 0; i < 4; ++i) nan[i] = qnan & ~keep[i];
  for (int a = 0; a < 2; ++a) {
    if (!k.axis[a].present) continue;
    float* out = a == 0 ? col : row;
    for (int h = 0; h < 2; ++h) {
      v_uint32x4 u[2];
      v_expand(value[a][h], u[0], u[1]);
      for (int j = 0; j < 2; ++j) {
        const v_float32x4 c =
            v_cvt_f32(v_reinterpret_as_s32(u[j])) * k.axis[a].scale + k.axis[a].bias;
        v_store(out + 8 * h + 4 * j, (c & keep[2 * h + j]) | nan[2 * h + j]);
      }
    }
  }
}

}  // namespace procam::vision::simd
