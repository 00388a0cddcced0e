#include "vision/storage_file.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <string_view>

#include "vision/input_limits.hpp"
#include "vision/nesting_depth.hpp"

namespace procam::vision {
namespace {

using Err = std::unexpected<std::string>;

// The parser cv::FileStorage (4.6) runs on reading: the signature at the start decides, the file
// name and the format flags do not.
std::expected<int, std::string> formatOf(const std::string& text) {
  std::string_view start(text);
  if (start.starts_with("\xEF\xBB\xBF")) start.remove_prefix(3);
  if (start.starts_with("%YAML")) return cv::FileStorage::FORMAT_YAML;
  if (start.starts_with("{")) return cv::FileStorage::FORMAT_JSON;
  if (start.starts_with("<?xml")) return cv::FileStorage::FORMAT_XML;
  return Err(start.empty() ? std::string("empty")
                           : std::string("neither '%YAML', '<?xml' nor '{' at its start"));
}

const char* syntaxName(int format) {
  switch (format) {
    case cv::FileStorage::FORMAT_XML:
      return "XML";
    case cv::FileStorage::FORMAT_JSON:
      return "JSON";
    default:
      return "YAML";
  }
}

// OpenCV's parse errors end "...(LINE): what": the line is all of it procam repeats.
int lineOf(const std::string& msg) {
  std::size_t end = msg.size();
  while (end > 0) {
    const auto close = msg.rfind("): ", end - 1);
    if (close == std::string::npos) return 0;
    const auto open = msg.rfind('(', close);
    if (open != std::string::npos && close - open > 1 && close - open < 10 &&
        std::all_of(msg.begin() + static_cast<std::ptrdiff_t>(open) + 1,
                    msg.begin() + static_cast<std::ptrdiff_t>(close),
                    [](unsigned char c) { return std::isdigit(c); }))
      return std::stoi(msg.substr(open + 1, close - open - 1));
    end = close;
  }
  return 0;
}

}  // namespace

std::expected<cv::FileStorage, std::string> openStorageText(const std::string& text,
                                                            const std::string& name,
                                                            const std::string& expected) {
  // "NAME[:LINE]: what: expected ..."
  auto fail = [&](int line, const std::string& what, const std::string& wanted) {
    return Err(name + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what +
               ": expected " + wanted);
  };
  auto format = formatOf(text);
  if (!format) return fail(0, "not an OpenCV FileStorage file (" + format.error() + ")", expected);
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    return fail(0, "byte " + std::to_string(nul) + ": NUL", "text (YAML, XML or JSON)");
  const NestedSyntax nested = *format == cv::FileStorage::FORMAT_XML    ? NestedSyntax::kXml
                              : *format == cv::FileStorage::FORMAT_JSON ? NestedSyntax::kJson
                                                                        : NestedSyntax::kYaml;
  const NestingScan scan = scanNesting(text, nested, kMaxNestingDepth);
  if (scan.tooDeep())
    return fail(scan.line,
                "nesting: more than " + std::to_string(kMaxNestingDepth) + " levels deep",
                "at most " + std::to_string(kMaxNestingDepth) + " levels of maps, lists or tags");
  if (scan.stall_line != 0)
    return fail(scan.stall_line, "document: begins with '-' after the end of the one before",
                "'---' before a second document");
  try {
    cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened())
      return fail(0, std::string("not readable as ") + syntaxName(*format), expected);
    return fs;
  } catch (const cv::Exception& e) {
    return fail(lineOf(e.msg), std::string(syntaxName(*format)) + " syntax: not well-formed",
                expected);
  } catch (const std::logic_error&) {
    // OpenCV 4.6's YAML parser builds a string of negative length from a key-less entry in a
    // flow map ("m: { a: 1, : d }") and std::string throws length_error (found by
    // fuzz_calibration): the same malformed file, without a line.
    return fail(0, std::string(syntaxName(*format)) + " syntax: not well-formed", expected);
  }
}

bool readMatrix(const cv::FileNode& node, cv::Mat& out) {
  out.release();
  if (!node.isMap() || !node["rows"].isInt() || !node["cols"].isInt()) return false;
  const long long rows = static_cast<int>(node["rows"]), cols = static_cast<int>(node["cols"]);
  const cv::FileNode data = node["data"];
  const long long values = data.isSeq() ? static_cast<long long>(data.size()) : 0;
  if (rows < 0 || cols < 0 || rows * cols > values) return false;
  try {
    node >> out;
  } catch (const cv::Exception&) {
    out.release();
    return false;
  }
  return true;
}

std::expected<cv::FileStorage, std::string> openStorageFile(const std::filesystem::path& path,
                                                            InputKind kind,
                                                            const std::string& expected) {
  auto text = readInputFile(path, kind, expected);
  if (!text) return Err(text.error());
  return openStorageText(*text, path.string(), expected);
}

}  // namespace procam::vision
