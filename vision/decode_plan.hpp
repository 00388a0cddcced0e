#pragma once
// What the streaming and the batch decoder share: which frames decide each bit, how, and the
// per-pixel state they accumulate (margins and code words) with the steps that update it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <expected>
#include <string>
#include <vector>

#include "vision/decode_kernels.hpp"
#include "vision/decode_simd.hpp"
#include "vision/decoder.hpp"

namespace procam::vision::detail {

struct BitSource {
  int pattern = -1;                                 // frame index
  int complement = -1;                              // frame index, or -1
  BitDecision decision = BitDecision::kComplement;  // resolved: never kAuto
};

struct DecodePlan {
  CodeSpec spec;
  std::vector<FrameTag> frames;
  DecodeOptions options;
  std::array<std::array<BitSource, 16>, kAxisCount> bits{};
  int white = -1;
  int black = -1;
  bool need_sum = false;  // a bit is decided against the white/black midpoint

  static std::expected<DecodePlan, std::string> make(const CodeSpec& spec,
                                                     std::vector<FrameTag> frames,
                                                     const DecodeOptions& options);
  bool hasReferences() const { return white >= 0; }
  // Code planes of 8 bits each that an axis needs (0 for an absent axis).
  int codePlanes(Axis a) const;
};

// Pointers to the state of a run of pixels (continuous). sum is null unless plan.need_sum;
// range is null without references; code[a][1] is null for words of 8 bits or fewer.
template <class T>
struct StatePlanes {
  T* range = nullptr;
  kernels::Wide<T>* sum = nullptr;
  T* margin = nullptr;
  std::array<std::array<std::uint8_t*, 2>, kAxisCount> code{};
};

template <class T>
StatePlanes<T> offsetBy(const StatePlanes<T>& s, std::size_t off);

// Starts a set: margins at their maximum, code words 0.
template <class T>
void clearState(const StatePlanes<T>& s, std::size_t n);

// One bit from its frames (complement or sum may be null when the decision does not use them).
template <class T>
void applyBit(const DecodePlan& plan, const StatePlanes<T>& s, Axis axis, int bit, const T* pattern,
              const T* complement, std::size_t n);

template <class T>
void applyReferences(const StatePlanes<T>& s, const T* white, const T* black, std::size_t n);

// Outputs for a run of pixels: col/row may be null for absent axes. The run is finished in blocks
// of kFinishBlock pixels so that the intermediate values (validity, code values) stay in L1
// between the passes over them. (Non-temporal stores for the outputs were tried: slower on the
// benchmark machine, whose L3 holds the 17 MB of outputs; see docs/decoding.md.)
inline constexpr std::size_t kFinishBlock = 1024;
struct FinishScratch {
  std::vector<std::uint8_t> valid;
  std::vector<std::uint16_t> value[kAxisCount];
  void reserve(std::size_t n);  // n is only an upper bound: at most kFinishBlock are kept
};
struct OutputRun {
  float* col = nullptr;
  float* row = nullptr;
  std::uint8_t* mask = nullptr;
  float* confidence = nullptr;
};
template <class T>
void finishRun(const DecodePlan& plan, const StatePlanes<T>& s, const OutputRun& out,
               FinishScratch& scratch, std::size_t n);

// The finish of 8-bit samples in vectors (simd::finishVector) applies unless a relative margin
// is asked for (margin * 1024 >= rel * range needs 32-bit lanes; the plain kernels do it). The
// streaming finish and the fused batch decoder both use it, so their results are the same bits.
bool vectorFinish(const DecodePlan& plan);
simd::FinishConsts finishConsts(const DecodePlan& plan);

// Allocates the result maps for an image size (keeps them where they already fit).
void prepareResult(const DecodePlan& plan, cv::Size size, DecodeResult& out);

}  // namespace procam::vision::detail
