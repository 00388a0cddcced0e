#include "vision/sequence_layout.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <sstream>

#include <opencv2/core/persistence.hpp>

#include "vision/storage_file.hpp"

namespace procam::vision {

namespace {

constexpr std::array kPresets{
    LayoutPreset{"opencv", "cols:pairs,rows:pairs,white,black",
                 "OpenCV GrayCodePattern::generate order (column bits MSB first as pattern, "
                 "inverse; then row bits), then white, then black: the shared sample "
                 "(kamino410/procam-calibration)"},
    LayoutPreset{"refs-pairs", "white,black,cols:pairs,rows:pairs",
                 "white, black, then column and row bits MSB first as pattern, complement"},
    LayoutPreset{"refs-plain", "white,black,cols:plain,rows:plain",
                 "white, black, then column and row bits MSB first, no complements "
                 "(bits thresholded at the white/black midpoint)"},
    LayoutPreset{"refs-cols", "white,black,cols:plain",
                 "white, black, then the column bits MSB first without complements "
                 "(a column-only code)"},
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> splitItems(std::string_view text) {
  std::vector<std::string_view> out;
  while (true) {
    const auto comma = text.find(',');
    out.push_back(trim(text.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return out;
}

std::string_view expandPreset(std::string_view text) {
  for (const auto& p : kPresets)
    if (trim(text) == p.name) return p.items;
  return text;
}

enum class AxisForm { kPairs, kPlain, kSplit, kPairsSkip };

void appendAxis(std::vector<FrameTag>& out, Axis axis, int bits, AxisForm form) {
  for (int b = bits - 1; b >= 0; --b) {
    out.push_back({FrameRole::kPattern, axis, b});
    if (form == AxisForm::kPairs) out.push_back({FrameRole::kComplement, axis, b});
    if (form == AxisForm::kPairsSkip) out.push_back({FrameRole::kSkip, Axis::kCols, 0});
  }
  if (form == AxisForm::kSplit)
    for (int b = bits - 1; b >= 0; --b) out.push_back({FrameRole::kComplement, axis, b});
}

std::expected<void, std::string> parseItem(std::string_view item, const CodeSpec& spec,
                                           std::vector<FrameTag>& out) {
  auto bad = [&](const std::string& why) {
    return std::unexpected("layout: item '" + std::string(item) + "': " + why);
  };
  if (item == "white") {
    out.push_back({FrameRole::kWhite, Axis::kCols, 0});
    return {};
  }
  if (item == "black") {
    out.push_back({FrameRole::kBlack, Axis::kCols, 0});
    return {};
  }
  if (item == "skip") {
    out.push_back({FrameRole::kSkip, Axis::kCols, 0});
    return {};
  }
  for (const Axis axis : {Axis::kCols, Axis::kRows}) {
    const std::string_view group = axis == Axis::kCols ? "cols" : "rows";
    const std::string_view single = axis == Axis::kCols ? "col" : "row";
    const AxisCode& code = spec.axis(axis);
    if (item.starts_with(group)) {
      std::string_view rest = item.substr(group.size());
      AxisForm form = AxisForm::kPairs;
      if (rest == ":plain") {
        form = AxisForm::kPlain;
      } else if (rest == ":split") {
        form = AxisForm::kSplit;
      } else if (rest == ":pairs-skip") {
        form = AxisForm::kPairsSkip;
      } else if (!rest.empty() && rest != ":pairs") {
        return bad("expected " + std::string(group) + ", " + std::string(group) + ":pairs, " +
                   std::string(group) + ":plain, " + std::string(group) + ":split or " +
                   std::string(group) + ":pairs-skip");
      }
      if (code.present) appendAxis(out, axis, code.bits, form);
      return {};
    }
    if (item.starts_with(single)) {
      std::string_view rest = item.substr(single.size());
      const bool complement = rest.ends_with('~');
      if (complement) rest.remove_suffix(1);
      int bit = -1;
      const auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), bit);
      if (rest.empty() || ec != std::errc() || end != rest.data() + rest.size())
        return bad("expected " + std::string(single) + "<bit> or " + std::string(single) +
                   "<bit>~ with bit a number");
      if (!code.present) return bad("the code has no " + std::string(group));
      if (bit < 0 || bit >= code.bits)
        return bad("bit " + std::to_string(bit) + " out of range, expected 0 to " +
                   std::to_string(code.bits - 1));
      out.push_back({complement ? FrameRole::kComplement : FrameRole::kPattern, axis, bit});
      return {};
    }
  }
  return bad(
      "expected white, black, skip, cols[:pairs|:plain|:split|:pairs-skip], rows[...], "
      "col<k>[~], row<k>[~] or a preset name");
}

std::expected<void, std::string> checkComplete(const std::vector<FrameTag>& frames,
                                               const CodeSpec& spec) {
  // Skipped frames may repeat: they stand for no frame of the code.
  for (std::size_t i = 0; i < frames.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (frames[i].role != FrameRole::kSkip && frames[i] == frames[j])
        return std::unexpected("layout: frame " + std::to_string(i) + " (" + frameName(frames[i]) +
                               ") repeats frame " + std::to_string(j) +
                               ", expected each frame once");
  auto has = [&](const FrameTag& t) { return std::ranges::find(frames, t) != frames.end(); };
  const bool white = has({FrameRole::kWhite, Axis::kCols, 0});
  const bool black = has({FrameRole::kBlack, Axis::kCols, 0});
  if (white != black)
    return std::unexpected(std::string("layout: has ") + (white ? "white" : "black") + " but no " +
                           (white ? "black" : "white") + ", expected both references or neither");
  for (const Axis axis : {Axis::kCols, Axis::kRows}) {
    const AxisCode& code = spec.axis(axis);
    if (!code.present) continue;
    for (int b = 0; b < code.bits; ++b) {
      const FrameTag p{FrameRole::kPattern, axis, b};
      const FrameTag c{FrameRole::kComplement, axis, b};
      if (!has(p))
        return std::unexpected("layout: no frame for " + frameName(p) + ", expected all " +
                               std::to_string(code.bits) + " bits of " + axisName(axis));
      if (!has(c) && !white)
        return std::unexpected("layout: " + frameName(p) +
                               " has no complement and there are no white/black references, "
                               "expected one or the other to decide the bit");
    }
  }
  return {};
}

}  // namespace

std::span<const LayoutPreset> layoutPresets() {
  return kPresets;
}

std::expected<std::vector<FrameTag>, std::string> parseLayout(std::string_view text,
                                                              const CodeSpec& spec) {
  const std::string_view items = expandPreset(text);
  if (trim(items).empty()) return std::unexpected("layout: empty, expected items or a preset");
  std::vector<FrameTag> frames;
  for (const auto item : splitItems(items)) {
    if (item.empty()) return std::unexpected("layout: empty item in '" + std::string(text) + "'");
    if (auto ok = parseItem(item, spec, frames); !ok) return std::unexpected(ok.error());
  }
  if (auto ok = checkComplete(frames, spec); !ok) return std::unexpected(ok.error());
  return frames;
}

std::string withoutComplements(std::string_view text) {
  std::string out;
  for (auto item : splitItems(expandPreset(text))) {
    if (item.ends_with('~')) continue;
    std::string s(item);
    if (s == "cols" || s == "cols:pairs" || s == "cols:split" || s == "cols:pairs-skip")
      s = "cols:plain";
    if (s == "rows" || s == "rows:pairs" || s == "rows:split" || s == "rows:pairs-skip")
      s = "rows:plain";
    if (!out.empty()) out += ',';
    out += s;
  }
  return out;
}

std::string frameName(const FrameTag& tag) {
  switch (tag.role) {
    case FrameRole::kWhite:
      return "white";
    case FrameRole::kBlack:
      return "black";
    case FrameRole::kSkip:
      return "skip";
    case FrameRole::kPattern:
    case FrameRole::kComplement:
      break;
  }
  return std::string(tag.axis == Axis::kCols ? "col" : "row") + std::to_string(tag.bit) +
         (tag.role == FrameRole::kComplement ? "~" : "");
}

std::expected<SequenceFile, std::string> readSequenceFile(const std::filesystem::path& path) {
  const std::string name = path.string();
  auto opened = openStorageFile(path, InputKind::kLayout,
                                "a sequence file (OpenCV YAML or XML, as procam patterns writes)");
  if (!opened) return std::unexpected(opened.error());
  const cv::FileStorage& fs = *opened;
  try {
    SequenceFile out;
    const cv::FileNode frames = fs["frames"];
    if (frames.isSeq()) {
      for (const auto& node : frames) {
        if (!node.isString())
          return std::unexpected(name +
                                 ": frames: an entry is not a string, expected items "
                                 "such as \"cols:pairs\" or \"white\"");
        if (!out.layout.empty()) out.layout += ',';
        out.layout += static_cast<std::string>(node);
      }
    } else if (fs["layout"].isString()) {
      out.layout = static_cast<std::string>(fs["layout"]);
    } else {
      return std::unexpected(name + ": no 'frames' list or 'layout' string, expected one");
    }
    if (!fs["proj_width"].empty() || !fs["proj_height"].empty()) {
      CodeParams p;
      auto readInt = [&](const char* key, int& value) -> std::expected<void, std::string> {
        const cv::FileNode n = fs[key];
        if (n.empty()) return {};
        if (!n.isInt())
          return std::unexpected(name + ": " + key + " is not an integer, expected one");
        value = static_cast<int>(n);
        return {};
      };
      int centred = 0;
      for (auto [key, value] : {std::pair<const char*, int*>{"proj_width", &p.proj_width},
                                {"proj_height", &p.proj_height},
                                {"step", &p.step},
                                {"bits_cols", &p.bits_cols},
                                {"bits_rows", &p.bits_rows},
                                {"centred", &centred}})
        if (auto ok = readInt(key, *value); !ok) return std::unexpected(ok.error());
      p.centred = centred != 0;
      if (!fs["codes"].empty()) {
        auto family = parseFamily("codes", fs["codes"].isString() ? std::string(fs["codes"]) : "");
        if (!family) return std::unexpected(name + ": " + family.error());
        p.family = *family;
      }
      if (!fs["axes"].empty()) {
        auto axes = parseAxes("axes", fs["axes"].isString() ? std::string(fs["axes"]) : "");
        if (!axes) return std::unexpected(name + ": " + axes.error());
        p.cols = axes->cols;
        p.rows = axes->rows;
      }
      out.code = p;
    }
    return out;
  } catch (const cv::Exception&) {
    return std::unexpected(name +
                           ": a field OpenCV cannot convert: expected 'frames' strings and "
                           "whole numbers as procam patterns writes them");
  }
}

std::string sequenceFileText(const CodeSpec& spec, std::string_view layout) {
  const CodeParams& p = spec.params();
  std::ostringstream out;
  out << "%YAML:1.0\n---\n";
  out << "# Written by procam patterns; `procam decode --layout` reads it.\n";
  out << "frames: [";
  bool first = true;
  for (auto item : splitItems(expandPreset(layout))) {
    out << (first ? " " : ", ") << '"' << item << '"';
    first = false;
  }
  out << " ]\n";
  out << "codes: " << familyName(p.family) << "\n";
  out << "axes: \"" << (p.cols ? "cols" : "") << (p.cols && p.rows ? "," : "")
      << (p.rows ? "rows" : "") << "\"\n";
  out << "proj_width: " << p.proj_width << "\nproj_height: " << p.proj_height << "\n";
  out << "step: " << p.step << "\n";
  out << "bits_cols: " << spec.axis(Axis::kCols).bits << "\n";
  out << "bits_rows: " << spec.axis(Axis::kRows).bits << "\n";
  out << "centred: " << (p.centred ? 1 : 0) << "\n";
  return out.str();
}

std::vector<cv::Mat> renderSequence(const CodeSpec& spec, std::span<const FrameTag> frames) {
  std::vector<cv::Mat> out;
  out.reserve(frames.size());
  const cv::Size size = spec.projectorSize();
  for (const auto& f : frames) {
    switch (f.role) {
      case FrameRole::kWhite:
        out.emplace_back(size, CV_8U, cv::Scalar(255));
        break;
      case FrameRole::kBlack:
      case FrameRole::kSkip:  // projected dark: nothing is measured in it
        out.emplace_back(size, CV_8U, cv::Scalar(0));
        break;
      case FrameRole::kPattern:
      case FrameRole::kComplement:
        out.push_back(spec.renderPlane(f.axis, f.bit, f.role == FrameRole::kComplement));
        break;
    }
  }
  return out;
}

}  // namespace procam::vision
