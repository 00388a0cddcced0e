#pragma once
// The per-pixel work of decoding, on runs of n pixels. The streaming decoder runs them over whole
// captures, the batch decoder over bands of every capture, so both give the same bits. Plain loops
// written for the compiler's vectoriser (no -march); the 8-bit pair decision runs the
// universal-intrinsics step of decode_simd.hpp, which the fused batch decoder also uses.
//
// Code planes hold each word's ZERO bits: a kernel sets the bit where the pixel's bit is 0
// (pattern <= complement), which is the comparison's own mask in vector code.
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace procam::vision::kernels {

// Samples are 8- or 16-bit; white + black needs the next wider type.
template <class T>
using Wide = std::conditional_t<sizeof(T) == 1, std::uint16_t, std::uint32_t>;

// range = white - black (0 where black is brighter), sum = white + black (when sum != nullptr).
template <class T>
void references(const T* white, const T* black, T* range, Wide<T>* sum, std::size_t n);

// Bit from pattern > complement; margin = min(margin, |pattern - complement|); where the bit is 0
// it is ORed into `code` at `shift` (code holds 8 bits of the word; wider words use two planes).
template <class T>
void pairBit(const T* pattern, const T* complement, T* margin, std::uint8_t* code, int shift,
             std::size_t n);

// Bit from 2 * pattern > white + black; margin = |2 * pattern - (white + black)|, which is on the
// same scale as |pattern - complement| (both span white - black).
template <class T>
void thresholdBit(const T* pattern, const Wide<T>* sum, T* margin, std::uint8_t* code, int shift,
                  std::size_t n);

// Bit from the pair, confirmed by the threshold: the margin is the smaller of both, and 0 where
// they disagree.
template <class T>
void bothBit(const T* pattern, const T* complement, const Wide<T>* sum, T* margin,
             std::uint8_t* code, int shift, std::size_t n);

// Validity from the margins: valid = margin >= min_margin and, with references,
// range >= min_range and margin >= relative * range. confidence = margin / range (references) or
// margin / full_scale.
struct ValidityParams {
  std::uint32_t min_margin = 0;
  std::uint32_t min_range = 0;
  float relative = 0.0f;
  float full_scale = 255.0f;
};
template <class T>
void validity(const T* margin, const T* range /* nullable */, const ValidityParams& p,
              std::uint8_t* valid, float* confidence, std::size_t n);

// Assembles one axis's words from its zero-bit planes (hi may be nullptr), converts Gray words
// to values, and clears `valid` where the value lies outside [first, last].
struct AxisParams {
  bool gray = true;
  std::uint32_t first = 0;
  std::uint32_t last = 0;
  std::uint32_t word_mask = 0;  // (1 << bits) - 1
};
void axisValues(const std::uint8_t* lo, const std::uint8_t* hi, const AxisParams& p,
                std::uint16_t* value, std::uint8_t* valid, std::size_t n);

// coordinate = scale * value + bias where valid, NaN elsewhere.
void coordinates(const std::uint16_t* value, const std::uint8_t* valid, float scale, float bias,
                 float* out, std::size_t n);

// mask = 255 where valid.
void maskFromValid(const std::uint8_t* valid, std::uint8_t* mask, std::size_t n);

}  // namespace procam::vision::kernels
