#pragma once
// Structured-light codes: which code word every projector column (and row) carries, and the
// projected planes that spell those words out one bit at a time.
#include <cstdint>
#include <expected>
#include <string>
#include <string_view>

#include <opencv2/core.hpp>

namespace procam::vision {

enum class CodeFamily { kGray, kBinary };
enum class Axis : int { kCols = 0, kRows = 1 };
inline constexpr int kAxisCount = 2;

// What the user asks for. Bits 0 means "the fewest that give every stripe its own code".
struct CodeParams {
  int proj_width = 0;
  int proj_height = 0;
  CodeFamily family = CodeFamily::kGray;
  bool cols = true;
  bool rows = true;
  int step = 1;       // projector pixels per code value (stripe width)
  int bits_cols = 0;  // 1..16, or 0 for automatic
  int bits_rows = 0;
  bool centred = false;  // shift the code so its middle falls on the projector's middle
};

// One axis of a resolved code. Code value c covers projector pixels
// [step*c - offset, step*c - offset + step).
struct AxisCode {
  bool present = false;
  int extent = 0;  // projector width (cols) or height (rows)
  int bits = 0;
  int step = 1;
  int offset = 0;
  std::uint32_t first_code = 0;  // codes whose stripe touches the projector
  std::uint32_t last_code = 0;

  std::uint32_t codeAt(int pixel) const {
    return static_cast<std::uint32_t>((pixel + offset) / step);
  }
  // Projector coordinate (pixel centres at integers) of the middle of stripe `code`; a
  // fractional code (sub-pixel) maps linearly.
  double centreOf(double code) const { return step * code - offset + (step - 1) * 0.5; }
  double codeOf(double coordinate) const { return (coordinate + offset - (step - 1) * 0.5) / step; }
};

class CodeSpec {
 public:
  // Checks the request; the message names the field, its value and what was expected.
  static std::expected<CodeSpec, std::string> make(const CodeParams& params);

  const CodeParams& params() const { return params_; }
  CodeFamily family() const { return params_.family; }
  const AxisCode& axis(Axis a) const { return axes_[static_cast<int>(a)]; }
  cv::Size projectorSize() const { return {params_.proj_width, params_.proj_height}; }

  // The word projected at a projector pixel along an axis (Gray- or binary-coded code value).
  std::uint32_t wordAt(Axis a, int pixel) const;

  // One 8-bit plane (255 = lit) of bit `bit` (0 = least significant) of axis `a`.
  cv::Mat renderPlane(Axis a, int bit, bool complement) const;

 private:
  CodeParams params_;
  AxisCode axes_[kAxisCount];
};

const char* axisName(Axis a);          // "cols" / "rows"
const char* familyName(CodeFamily f);  // "gray" / "binary"

// Fields as users type them; errors name `field` and the expected form. Sizes are bounded by
// kMaxImageSide and kMaxImagePixels (input_limits.hpp).
std::expected<cv::Size, std::string> parseSize(std::string_view field, std::string_view text);
std::expected<CodeFamily, std::string> parseFamily(std::string_view field, std::string_view text);
struct AxesChoice {
  bool cols = false;
  bool rows = false;
};
std::expected<AxesChoice, std::string> parseAxes(std::string_view field, std::string_view text);

}  // namespace procam::vision
