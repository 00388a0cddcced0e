#include "hw/yaml_sections.hpp"

#include <filesystem>
#include <optional>
#include <sstream>
#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "vision/input_file.hpp"
#include "vision/input_limits.hpp"
#include "vision/nesting_depth.hpp"

namespace procam::hw {

bool isName(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char ch : s) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                    (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' || ch == '.';
    if (!ok) return false;
  }
  return true;
}

std::expected<std::string, std::string> readDescriptionFile(const std::string& path,
                                                            const std::string& expected) {
  return vision::readInputFile(path, vision::InputKind::kDescription, expected);
}

std::string resolveIn(const std::string& folder, const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path joined = fs::path(folder) / path;
  std::error_code ec;
  const fs::path full = fs::absolute(joined, ec);
  if (ec) return joined.lexically_normal().string();  // no working directory to anchor it
  // Folders are followed through their symlinks ('..' after a linked folder goes where the system
  // goes); the file keeps the name written, so a linked file's own relative paths stay beside it.
  const fs::path name = full.filename();
  const bool file_name = !name.empty() && name != "." && name != "..";
  const fs::path folders = fs::weakly_canonical(file_name ? full.parent_path() : full, ec);
  if (ec) return full.lexically_normal().string();
  return (file_name ? folders / name : folders).string();
}

namespace {

// Where each document of a stream starts; the rest of the events are not needed.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// yaml-cpp 0.7 loops forever on a document whose first token is ',' (", x", or "---" then ","):
// it returns an empty document without taking the token, again and again, so LoadAll never
// returns and fills memory (found by fuzz_unit). The stream's documents are walked first; two
// that start at the same place are that loop, and the place is returned.
std::optional<YAML::Mark> stalledDocument(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  DocumentStarts docs;
  while (parser.HandleNextDocument(docs)) {
    const std::size_t n = docs.starts.size();
    if (n >= 2 && docs.starts[n - 1].pos == docs.starts[n - 2].pos) return docs.starts[n - 1];
  }
  return std::nullopt;
}

}  // namespace

void parseDocument(const std::string& text, Diagnostics& diag, const std::string& empty_expected,
                   const std::string& readable_expected,
                   const std::function<void(MapReader&)>& read) {
  // yaml-cpp guards its own recursion (2,000 levels); this refuses sooner, with procam's words.
  const vision::NestingScan scan = vision::scanYamlNesting(text, vision::kMaxNestingDepth);
  if (scan.tooDeep()) {
    diag.addAt(scan.line, "nesting",
               "more than " + std::to_string(vision::kMaxNestingDepth) + " levels deep",
               "at most " + std::to_string(vision::kMaxNestingDepth) + " levels of maps and lists");
    return;
  }
  try {
    if (const auto stall = stalledDocument(text)) {
      diag.add(*stall, "YAML syntax (column " + std::to_string(stall->column + 1) + ")",
               "',' outside a flow list or map", "well-formed YAML");
      return;
    }
    const std::vector<YAML::Node> docs = YAML::LoadAll(text);
    if (docs.empty() || (docs.size() == 1 && docs[0].IsNull())) {
      diag.addAt(1, "document", "empty", empty_expected);
      return;
    }
    if (docs.size() > 1)
      diag.add(docs[1].Mark(), "document", "a second YAML document",
               "one document (no second '---')");
    MapReader top(diag, docs[0], "", docs[0].Mark());
    if (top.isMap()) read(top);
  } catch (const YAML::Exception& e) {
    diag.add(e.mark, "YAML syntax (column " + std::to_string(e.mark.column + 1) + ")", e.msg,
             "well-formed YAML");
  } catch (const std::exception& e) {
    diag.addAt(1, "document", e.what(), readable_expected);
  }
}

std::optional<MapReader> section(MapReader& m, std::string_view key, bool required) {
  auto node = m.find(key, required, "a map of settings");
  if (!node) return std::nullopt;
  MapReader s(m.diagnostics(), *node, m.keyPath(key), m.keyMark(key));
  if (!s.isMap()) return std::nullopt;
  return s;
}

bool forEachItem(MapReader& m, std::string_view key, bool required, std::size_t lo, std::size_t hi,
                 const std::string& expected, const std::function<void(MapReader&)>& fn) {
  auto node = m.find(key, required, expected);
  if (!node) return false;
  if (!isListOrReport(m.diagnostics(), *node, m.keyPath(key), m.keyMark(key), expected))
    return false;
  if (node->size() < lo || node->size() > hi) {
    m.reject(key, expected + " (" + std::to_string(node->size()) + " given)");
    return false;
  }
  for (std::size_t i = 0; i < node->size(); ++i) {
    const YAML::Node item = (*node)[i];
    MapReader r(m.diagnostics(), item, m.keyPath(key) + "[" + std::to_string(i) + "]",
                item.Mark().is_null() ? m.keyMark(key) : item.Mark());
    if (r.isMap()) fn(r);
  }
  return true;
}

void checkUnique(MapReader& m, std::vector<std::pair<std::string, std::string>>& seen,
                 const std::string& name, const std::string& noun) {
  if (name.empty()) return;
  for (const auto& [other, at] : seen)
    if (other == name) {
      m.reject("name", "a name no other " + noun + " has ('" + name + "' is already " + at + ")");
      return;
    }
  const std::string path = m.keyPath("");
  seen.emplace_back(name, path.substr(0, path.size() - 1));  // "projectors[1]." -> "projectors[1]"
}

}  // namespace procam::hw
