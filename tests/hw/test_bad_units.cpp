// The corpus of bad unit files (tests/hw/bad_units/): each file says in "# expect: LINE | SUBJECT |
// PHRASE" comments which errors it must give, and loading it must give exactly those, each as
// "FILE:LINE: SUBJECT...: expected ...PHRASE", and nothing else.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hw/unit_description.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::hw {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

struct Expectation {
  int line = 0;
  std::string subject;
  std::string phrase;
};

std::string trim(std::string s) {
  s.erase(0, s.find_first_not_of(' '));
  s.erase(s.find_last_not_of(' ') + 1);
  return s;
}

std::vector<Expectation> expectationsOf(const fs::path& file) {
  std::vector<Expectation> out;
  std::ifstream in(file);
  const std::string tag = "# expect:";
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(tag, 0) != 0) continue;
    std::istringstream fields(line.substr(tag.size()));
    std::string line_no, subject, phrase;
    std::getline(fields, line_no, '|');
    std::getline(fields, subject, '|');
    std::getline(fields, phrase);
    out.push_back({std::stoi(trim(line_no)), trim(subject), trim(phrase)});
  }
  return out;
}

std::vector<std::string> linesOf(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<fs::path> corpus() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(test::sourceDir() / "tests" / "hw" / "bad_units"))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// True when `message` is "FILE:LINE: SUBJECT...: expected ..." with `phrase` after "expected".
bool matches(const std::string& message, const std::string& file, const Expectation& e) {
  const std::string head = file + ":" + std::to_string(e.line) + ": " + e.subject;
  if (message.rfind(head, 0) != 0) return false;
  const auto expected = message.find(": expected ", head.size());
  return expected != std::string::npos && message.find(e.phrase, expected) != std::string::npos;
}

TEST(BadUnits, CorpusCoversTheKindsOfMistake) {
  const auto files = corpus();
  EXPECT_GE(files.size(), 15u);
  for (const char* must :
       {"unknown_key", "wrong_type_integer", "negative_exposure", "zero_width",
        "too_many_slots_dlpc350", "exposure_longer_than_slot", "bad_led_letters",
        "duplicate_task_names", "yaml_syntax_error", "empty", "non_map_root", "several_errors"})
    EXPECT_TRUE(std::any_of(files.begin(), files.end(), [&](auto& f) { return f.stem() == must; }))
        << must;
}

TEST(BadUnits, EachFileGivesExactlyItsErrorsWithFileLineKeyAndExpected) {
  for (const auto& file : corpus()) {
    SCOPED_TRACE(file.filename().string());
    const auto expectations = expectationsOf(file);
    ASSERT_FALSE(expectations.empty()) << "a corpus file must say what it expects";
    const auto result = loadUnitFile(file.string());
    ASSERT_FALSE(result.has_value());
    const auto messages = linesOf(result.error());
    EXPECT_EQ(messages.size(), expectations.size()) << result.error();
    for (const auto& e : expectations)
      EXPECT_TRUE(std::any_of(messages.begin(), messages.end(),
                              [&](auto& m) { return matches(m, file.string(), e); }))
          << "no message " << file.string() << ":" << e.line << ": " << e.subject
          << "...: expected ..." << e.phrase << "\n got:\n"
          << result.error();
  }
}

TEST(BadUnits, ZeroByteFileIsEmpty) {
  TempDir dir;
  const auto file = (dir.path() / "zero.yaml").string();
  std::ofstream(file).close();
  const auto r = loadUnitFile(file);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(),
            file +
                ":1: document: empty: expected a map of unit settings with at least 'name' "
                "and 'projectors'");
}

TEST(BadUnits, MissingFileAndDirectoryAreOneLineEach) {
  TempDir dir;
  const auto missing = (dir.path() / "nope.yaml").string();
  auto r = loadUnitFile(missing);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().rfind(missing + ": cannot read (", 0), 0u) << r.error();
  EXPECT_NE(r.error().find("expected a readable YAML unit description"), std::string::npos);
  r = loadUnitFile(dir.path().string());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error(),
            dir.path().string() + ": is a directory: expected a readable YAML unit description");
}

TEST(BadUnits, GarbageNeverThrows) {
  // Inputs that have crashed YAML readers: binary, deep nesting, tabs, unterminated quotes,
  // anchors to nothing, keys that are maps.
  const std::vector<std::string> inputs = {std::string("\0\x01\xff\xfe", 4),
                                           std::string(5000, '['),
                                           "\tname: x\n",
                                           "name: \"abc\n",
                                           "name: *nothing\n",
                                           "{a: 1}: 2\n",
                                           "? [a]\n: b\n",
                                           "name: x\nprojectors: {a: 1}\n",
                                           "name: x\nprojectors:\n  - 5\n",
                                           "name: x\nprojectors:\n  - {width: [1]}\n",
                                           "&a [*a]\n",
                                           "name: x\ncameras: 3\nprojectors: []\n"};
  for (const auto& text : inputs) {
    std::expected<UnitDescription, std::string> r;
    EXPECT_NO_THROW(r = parseUnitText(text, "g.yaml")) << text;
    ASSERT_FALSE(r.has_value()) << text;
    for (const auto& line : linesOf(r.error())) {
      EXPECT_EQ(line.rfind("g.yaml:", 0), 0u) << line;
      EXPECT_NE(line.find("expected"), std::string::npos) << line;
    }
  }
}

}  // namespace
}  // namespace procam::hw
