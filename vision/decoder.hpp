#pragma once
// Structured-light decoding: from captures of a coded sequence to, at every camera pixel, the
// projector column and row that lit it.
//
//   auto spec = CodeSpec::make({.proj_width = 1024, .proj_height = 768});
//   auto frames = parseLayout("opencv", *spec);
//   auto maps = decode(*spec, *frames, captures, {});     // batch
//
//   auto dec = StreamingDecoder::create(*spec, *frames, {1280, 1024}, CV_8U, {});
//   dec->add(tag, capture);  ... (any order, one capture at a time)
//   dec->finish(result);     // ready for the next set
#include <cstddef>
#include <expected>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/code_pattern.hpp"
#include "vision/sequence_layout.hpp"

namespace procam::vision {

enum class BitDecision {
  kAuto,        // pattern vs complement where there is one, else the white/black midpoint
  kComplement,  // pattern vs complement (every bit needs its complement)
  kThreshold,   // pattern vs (white + black) / 2 (needs both references)
  kBoth,        // pattern vs complement, and the midpoint must agree (needs everything)
};

struct DecodeOptions {
  BitDecision decision = BitDecision::kAuto;
  // Shadow: white - black must exceed this (capture levels; OpenCV's blackThreshold, 40).
  double shadow_threshold = 40.0;
  // Every bit's margin (|pattern - complement|, or |2 pattern - white - black|) must reach this
  // (capture levels; OpenCV's whiteThreshold, 5).
  double min_margin = 5.0;
  // ... and this fraction of white - black (references only; 0 = off).
  double min_relative_margin = 0.0;
  // Refine coordinates within the stripe from where the finest crossings lie (docs/decoding.md).
  bool subpixel = false;
  // Half-width in camera pixels of the window of stripe boundaries each sub-pixel value is
  // fitted to: larger averages more noise, smaller follows sharper curvature.
  int subpixel_radius = 3;
};

struct DecodeResult {
  cv::Mat col;         // CV_32F projector column at the stripe centre (or sub-pixel); NaN invalid
  cv::Mat row;         // CV_32F projector row; both empty for an axis the code does not have
  cv::Mat mask;        // CV_8U, 255 where every decoded axis is valid
  cv::Mat confidence;  // CV_32F smallest bit margin / (white - black), or / full scale without
                       // references; 0 in shadow
  double validFraction() const;
};

class StreamingDecoder {
 public:
  // Allocates everything the set will need; `depth` is CV_8U or CV_16U.
  static std::expected<StreamingDecoder, std::string> create(const CodeSpec& spec,
                                                             std::vector<FrameTag> frames,
                                                             cv::Size size, int depth,
                                                             const DecodeOptions& options);
  StreamingDecoder(StreamingDecoder&&) noexcept;
  StreamingDecoder& operator=(StreamingDecoder&&) noexcept;
  ~StreamingDecoder();

  // One capture of frame `index` of the layout (or the frame with this tag), in any order.
  // O(pixels); copies the capture only while its partner (or the references) is still missing.
  std::expected<void, std::string> add(std::size_t index, const cv::Mat& capture);
  std::expected<void, std::string> add(const FrameTag& tag, const cv::Mat& capture);

  bool complete() const;
  // The maps of the completed set (reusing `out`'s buffers when they fit); the decoder then
  // starts a new set. Fails, naming the missing frames, when the set is incomplete.
  std::expected<void, std::string> finish(DecodeResult& out);
  // Forgets the captures of the current set.
  void reset();

  const std::vector<FrameTag>& frames() const;

 private:
  struct Impl;
  explicit StreamingDecoder(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Decodes a whole set at once (captures in layout order, all the same size, CV_8UC1 or
// CV_16UC1). Same bit decisions as the streaming decoder, computed band by band so every
// capture is read once.
std::expected<DecodeResult, std::string> decode(const CodeSpec& spec,
                                                std::span<const FrameTag> frames,
                                                std::span<const cv::Mat> captures,
                                                const DecodeOptions& options);
// The same into `out`, reusing its buffers when they fit (no allocation for repeated sets).
std::expected<void, std::string> decode(const CodeSpec& spec, std::span<const FrameTag> frames,
                                        std::span<const cv::Mat> captures,
                                        const DecodeOptions& options, DecodeResult& out);

}  // namespace procam::vision
