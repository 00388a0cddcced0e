#pragma once
// Which captured (or projected) frame is which: a sequence layout lists the frames in order, so
// folders written by other tools decode without renaming.
//
// Text form: comma-separated items, or one preset name.
//   white, black            the reference frames (all on, all off)
//   cols, cols:pairs        every column bit, most significant first, each as pattern then
//                           complement
//   cols:plain              every column bit, most significant first, patterns only
//   cols:split              all column patterns (MSB first), then all their complements
//   col<k>, col<k>~         one column bit k (0 = least significant), pattern or complement
//   rows..., row<k>...      the same for rows
//   cols:pairs-skip         every column bit as pattern then complement, the complement frame
//                           skipped (a set with complements decoded as a plain code)
//   skip                    one frame that is not used (a repeated frame, a settling frame)
// Axis items for an axis the code does not have are left out, so presets also fit one-axis codes.
#include <cstdint>
#include <expected>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vision/code_pattern.hpp"

namespace procam::vision {

// kSkip: a frame of the folder (or sequence) that decoding does not use; it still counts in the
// order, so the frames after it keep their places.
enum class FrameRole { kPattern, kComplement, kWhite, kBlack, kSkip };

struct FrameTag {
  FrameRole role = FrameRole::kPattern;
  Axis axis = Axis::kCols;  // pattern and complement only
  int bit = 0;              // 0 = least significant; pattern and complement only
  friend bool operator==(const FrameTag&, const FrameTag&) = default;
};

struct LayoutPreset {
  std::string_view name;
  std::string_view items;
  std::string_view description;
};

// The named layouts (documented in docs/decoding.md).
std::span<const LayoutPreset> layoutPresets();

// A preset name or an item list, expanded for `spec`. Checks that every frame appears once and
// that every bit of every axis can be decided (a complement, or both references).
std::expected<std::vector<FrameTag>, std::string> parseLayout(std::string_view text,
                                                              const CodeSpec& spec);

// Turns pattern/complement pairs into patterns only (for --no-complement).
std::string withoutComplements(std::string_view items);

// "col9", "col9~", "white", "skip", ...
std::string frameName(const FrameTag& tag);

// A sequence description file (OpenCV FileStorage YAML or XML):
//   frames: [ "cols:pairs", "rows:pairs", white, black ]   (or  layout: opencv)
// and, optionally, the code it was made for: codes (gray|binary), proj_width, proj_height, step,
// bits_cols, bits_rows, centred (0|1), axes ("cols,rows").
struct SequenceFile {
  std::string layout;              // item list or preset name
  std::optional<CodeParams> code;  // when the file carries proj_width and proj_height
};
std::expected<SequenceFile, std::string> readSequenceFile(const std::filesystem::path& path);
// YAML text describing `spec` and `layout` (written by `procam patterns` beside the images).
std::string sequenceFileText(const CodeSpec& spec, std::string_view layout);

// The frames a sequence projects, in order (8-bit, projector size).
std::vector<cv::Mat> renderSequence(const CodeSpec& spec, std::span<const FrameTag> frames);

}  // namespace procam::vision
