#include "vision/code_pattern.hpp"

#include <charconv>

#include "vision/gray_code.hpp"
#include "vision/input_limits.hpp"

namespace procam::vision {

namespace {

std::expected<AxisCode, std::string> resolveAxis(const char* name, int extent, int step,
                                                 int bits_requested, bool centred) {
  AxisCode a;
  a.present = true;
  a.extent = extent;
  a.step = step;
  const auto stripes = static_cast<std::uint32_t>((extent + step - 1) / step);
  const int needed = bitsFor(stripes);
  if (bits_requested == 0) {
    a.bits = needed;
  } else if (bits_requested < 1 || bits_requested > 16) {
    return std::unexpected(std::string("code: bits_") + name + " = " +
                           std::to_string(bits_requested) + ", expected 1 to 16 (or 0: automatic)");
  } else if (bits_requested < needed) {
    return std::unexpected(
        std::string("code: bits_") + name + " = " + std::to_string(bits_requested) + " gives " +
        std::to_string(1u << bits_requested) + " stripes of " + std::to_string(step) +
        " px, too few for " + std::to_string(extent) + " px; expected at least " +
        std::to_string(needed) + " bits or a wider step");
  } else {
    a.bits = bits_requested;
  }
  if (a.bits > 16)
    return std::unexpected(std::string("code: ") + name + " need " + std::to_string(a.bits) +
                           " bits at step " + std::to_string(step) +
                           ", expected at most 16; use a wider step");
  const long long span = (1LL << a.bits) * step;
  // Centring as in Lanman and Taubin, "Build your own 3D scanner" (SIGGRAPH 2009 course): the
  // unused code values are split evenly between both ends.
  a.offset = centred ? static_cast<int>((span - extent) / 2) : 0;
  a.first_code = static_cast<std::uint32_t>(a.offset / step);
  a.last_code = static_cast<std::uint32_t>((extent - 1 + a.offset) / step);
  return a;
}

}  // namespace

std::expected<CodeSpec, std::string> CodeSpec::make(const CodeParams& p) {
  if (p.proj_width < 1 || p.proj_width > kMaxImageSide || p.proj_height < 1 ||
      p.proj_height > kMaxImageSide || std::int64_t{p.proj_width} * p.proj_height > kMaxImagePixels)
    return std::unexpected("code: projector size " + std::to_string(p.proj_width) + "x" +
                           std::to_string(p.proj_height) + ", expected 1 to " +
                           std::to_string(kMaxImageSide) + " on each side and at most " +
                           std::to_string(kMaxImagePixels) + " pixels in all");
  if (p.step < 1 || p.step > 65536)
    return std::unexpected("code: step = " + std::to_string(p.step) + ", expected 1 to 65536");
  if (!p.cols && !p.rows) return std::unexpected("code: axes empty, expected cols, rows or both");
  CodeSpec s;
  s.params_ = p;
  if (p.cols) {
    auto a = resolveAxis("cols", p.proj_width, p.step, p.bits_cols, p.centred);
    if (!a) return std::unexpected(a.error());
    s.axes_[0] = *a;
  }
  if (p.rows) {
    auto a = resolveAxis("rows", p.proj_height, p.step, p.bits_rows, p.centred);
    if (!a) return std::unexpected(a.error());
    s.axes_[1] = *a;
  }
  return s;
}

std::uint32_t CodeSpec::wordAt(Axis a, int pixel) const {
  const std::uint32_t code = axis(a).codeAt(pixel);
  return params_.family == CodeFamily::kGray ? toGray(code) : code;
}

cv::Mat CodeSpec::renderPlane(Axis a, int bit, bool complement) const {
  cv::Mat plane(params_.proj_height, params_.proj_width, CV_8U);
  const std::uint8_t on = complement ? 0 : 255;
  const std::uint8_t off = complement ? 255 : 0;
  if (a == Axis::kCols) {
    // Every row is the same: build one and copy it.
    auto* first = plane.ptr<std::uint8_t>(0);
    for (int x = 0; x < plane.cols; ++x) first[x] = ((wordAt(a, x) >> bit) & 1u) ? on : off;
    for (int y = 1; y < plane.rows; ++y) plane.row(0).copyTo(plane.row(y));
  } else {
    for (int y = 0; y < plane.rows; ++y)
      plane.row(y).setTo(((wordAt(a, y) >> bit) & 1u) ? on : off);
  }
  return plane;
}

std::expected<cv::Size, std::string> parseSize(std::string_view field, std::string_view text) {
  const auto x = text.find('x');
  int w = 0, h = 0;
  if (x != std::string_view::npos) {
    const auto [wend, wec] = std::from_chars(text.data(), text.data() + x, w);
    const auto [hend, hec] = std::from_chars(text.data() + x + 1, text.data() + text.size(), h);
    if (wec == std::errc() && hec == std::errc() && wend == text.data() + x &&
        hend == text.data() + text.size() && x > 0 && w > 0 && h > 0 && w <= kMaxImageSide &&
        h <= kMaxImageSide && std::int64_t{w} * h <= kMaxImagePixels)
      return cv::Size(w, h);
  }
  return std::unexpected(std::string(field) + " '" + std::string(text) +
                         "': expected WIDTHxHEIGHT in pixels, at most " +
                         std::to_string(kMaxImageSide) + " a side and " +
                         std::to_string(kMaxImagePixels) + " in all, e.g. 1024x768");
}

std::expected<CodeFamily, std::string> parseFamily(std::string_view field, std::string_view text) {
  if (text == "gray") return CodeFamily::kGray;
  if (text == "binary") return CodeFamily::kBinary;
  return std::unexpected(std::string(field) + " '" + std::string(text) +
                         "': expected gray or binary");
}

std::expected<AxesChoice, std::string> parseAxes(std::string_view field, std::string_view text) {
  AxesChoice a;
  std::string_view rest = text;
  while (true) {
    const auto comma = rest.find(',');
    const std::string_view item = rest.substr(0, comma);
    if (item == "cols") {
      a.cols = true;
    } else if (item == "rows") {
      a.rows = true;
    } else {
      return std::unexpected(std::string(field) + " '" + std::string(text) +
                             "': expected cols, rows or cols,rows");
    }
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return a;
}

const char* axisName(Axis a) {
  return a == Axis::kCols ? "cols" : "rows";
}
const char* familyName(CodeFamily f) {
  return f == CodeFamily::kGray ? "gray" : "binary";
}

}  // namespace procam::vision
