#include "vision/decode_kernels.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "vision/decode_simd.hpp"

namespace procam::vision::kernels {

namespace {

template <class T, class W>
T saturate(W v) {
  return static_cast<T>(std::min<W>(v, std::numeric_limits<T>::max()));
}

}  // namespace

template <class T>
void references(const T* white, const T* black, T* range, Wide<T>* sum, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    const T w = white[i], b = black[i];
    range[i] = static_cast<T>(w > b ? w - b : 0);
  }
  if (!sum) return;
  for (std::size_t i = 0; i < n; ++i)
    sum[i] = static_cast<Wide<T>>(Wide<T>(white[i]) + Wide<T>(black[i]));
}

template <class T>
void pairBit(const T* pattern, const T* complement, T* margin, std::uint8_t* code, int shift,
             std::size_t n) {
  // The bit's value as a byte constant: a per-lane variable shift would widen the lanes.
  const auto one = static_cast<std::uint8_t>(1u << shift);
  std::size_t i = 0;
  if constexpr (sizeof(T) == 1) {
    const cv::v_uint8x16 bit = cv::v_setall_u8(one);
    for (; i + simd::kLanes <= n; i += simd::kLanes) {
      cv::v_uint8x16 m = cv::v_load(margin + i), z = cv::v_load(code + i);
      simd::pairStep(cv::v_load(pattern + i), cv::v_load(complement + i), bit, m, z);
      cv::v_store(margin + i, m);
      cv::v_store(code + i, z);
    }
  }
  for (; i < n; ++i) {
    const T a = pattern[i], b = complement[i];
    const T d = static_cast<T>(std::max(a, b) - std::min(a, b));
    margin[i] = std::min(margin[i], d);
    code[i] = static_cast<std::uint8_t>(code[i] | (a > b ? 0 : one));
  }
}

template <class T>
void thresholdBit(const T* pattern, const Wide<T>* sum, T* margin, std::uint8_t* code, int shift,
                  std::size_t n) {
  using W = Wide<T>;
  const auto one = static_cast<std::uint8_t>(1u << shift);
  for (std::size_t i = 0; i < n; ++i) {
    const W a = static_cast<W>(W(pattern[i]) * 2u), s = sum[i];
    const T d = saturate<T>(static_cast<W>(std::max(a, s) - std::min(a, s)));
    margin[i] = std::min(margin[i], d);
    code[i] = static_cast<std::uint8_t>(code[i] | (a > s ? 0 : one));
  }
}

template <class T>
void bothBit(const T* pattern, const T* complement, const Wide<T>* sum, T* margin,
             std::uint8_t* code, int shift, std::size_t n) {
  using W = Wide<T>;
  const auto one = static_cast<std::uint8_t>(1u << shift);
  for (std::size_t i = 0; i < n; ++i) {
    const T a = pattern[i], b = complement[i];
    const W a2 = static_cast<W>(W(a) * 2u), s = sum[i];
    const bool bit = a > b;
    const T dp = static_cast<T>(std::max(a, b) - std::min(a, b));
    const T dt = saturate<T>(static_cast<W>(std::max(a2, s) - std::min(a2, s)));
    const T d = bit == (a2 > s) ? std::min(dp, dt) : T(0);
    margin[i] = std::min(margin[i], d);
    code[i] = static_cast<std::uint8_t>(code[i] | (bit ? 0 : one));
  }
}

template <class T>
void validity(const T* margin, const T* range, const ValidityParams& p, std::uint8_t* valid,
              float* confidence, std::size_t n) {
  // Integer tests and integer selects only: float compares and selects would keep the loops
  // from vectorising without -ffast-math.
  if (!range) {
    const float inv = 1.0f / p.full_scale;
    for (std::size_t i = 0; i < n; ++i) valid[i] = margin[i] >= p.min_margin;
    for (std::size_t i = 0; i < n; ++i)
      confidence[i] = static_cast<float>(static_cast<std::int32_t>(margin[i])) * inv;
    return;
  }
  // margin >= relative * range, as margin * 1024 >= round(relative * 1024) * range.
  const auto rel =
      static_cast<std::uint32_t>(std::lround(std::clamp(p.relative, 0.0f, 1.0f) * 1024.0f));
  if (rel == 0) {
    // The usual case (no relative margin): compare in the samples' own width, 16 lanes of 8-bit
    // samples a vector instead of 4 widened ones. Thresholds above the range can never be met.
    constexpr std::uint32_t kMax = std::numeric_limits<T>::max();
    const bool never = p.min_margin > kMax || p.min_range > kMax;
    const T mm = static_cast<T>(std::min(p.min_margin, kMax));
    const T mr = static_cast<T>(std::min(p.min_range, kMax));
    for (std::size_t i = 0; i < n; ++i)
      valid[i] = static_cast<std::uint8_t>((margin[i] >= mm) & (range[i] >= mr) & !never);
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t m = margin[i], r = range[i];
      valid[i] = static_cast<std::uint8_t>((m >= p.min_margin) & (r >= p.min_range) &
                                           (m * 1024u >= rel * r));
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t r = range[i];
    const std::int32_t d = r + (r == 0);
    const std::int32_t m = std::min<std::int32_t>(margin[i], d) * (r != 0);
    confidence[i] = static_cast<float>(m) / static_cast<float>(d);
  }
}

void axisValues(const std::uint8_t* lo, const std::uint8_t* hi, const AxisParams& p,
                std::uint16_t* value, std::uint8_t* valid, std::size_t n) {
  // The planes hold the word's zero bits (and only bits of the word), so XOR inverts them.
  const auto mask = static_cast<std::uint16_t>(p.word_mask);
  if (hi) {
    for (std::size_t i = 0; i < n; ++i)
      value[i] = static_cast<std::uint16_t>((lo[i] | (hi[i] << 8)) ^ mask);
  } else {
    for (std::size_t i = 0; i < n; ++i) value[i] = static_cast<std::uint16_t>(lo[i] ^ mask);
  }
  if (p.gray) {
    // Prefix XOR of the higher bits turns a Gray word into its value.
    for (std::size_t i = 0; i < n; ++i) {
      std::uint16_t g = value[i];
      g = static_cast<std::uint16_t>(g ^ (g >> 1));
      g = static_cast<std::uint16_t>(g ^ (g >> 2));
      g = static_cast<std::uint16_t>(g ^ (g >> 4));
      g = static_cast<std::uint16_t>(g ^ (g >> 8));
      value[i] = g;
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    valid[i] = static_cast<std::uint8_t>(valid[i] & (value[i] >= p.first) & (value[i] <= p.last));
}

void coordinates(const std::uint16_t* value, const std::uint8_t* valid, float scale, float bias,
                 float* out, std::size_t n) {
  // NaN by bit mask rather than a float select, so that the loop vectorises.
  constexpr std::uint32_t kNaN = 0x7FC00000u;
  for (std::size_t i = 0; i < n; ++i) {
    const float c = static_cast<float>(static_cast<std::int32_t>(value[i])) * scale + bias;
    const std::uint32_t keep = 0u - static_cast<std::uint32_t>(valid[i] != 0);
    out[i] = std::bit_cast<float>((std::bit_cast<std::uint32_t>(c) & keep) | (kNaN & ~keep));
  }
}

void maskFromValid(const std::uint8_t* valid, std::uint8_t* mask, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) mask[i] = static_cast<std::uint8_t>(valid[i] ? 255 : 0);
}

#define PROCAM_DECODE_KERNELS(T)                                                                \
  template void references<T>(const T*, const T*, T*, Wide<T>*, std::size_t);                   \
  template void pairBit<T>(const T*, const T*, T*, std::uint8_t*, int, std::size_t);            \
  template void thresholdBit<T>(const T*, const Wide<T>*, T*, std::uint8_t*, int, std::size_t); \
  template void bothBit<T>(const T*, const T*, const Wide<T>*, T*, std::uint8_t*, int,          \
                           std::size_t);                                                        \
  template void validity<T>(const T*, const T*, const ValidityParams&, std::uint8_t*, float*,   \
                            std::size_t);
PROCAM_DECODE_KERNELS(std::uint8_t)
PROCAM_DECODE_KERNELS(std::uint16_t)
#undef PROCAM_DECODE_KERNELS

}  // namespace procam::vision::kernels
