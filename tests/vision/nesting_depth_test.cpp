// The depth scanners (vision/nesting_depth.hpp): the depth of what procam and OpenCV write, the
// levels OpenCV's parsers would open in hostile text (deep flows and blocks, keys and quotes that
// hide or do not hide brackets), the line reported, and the files of the repository and the
// shared sample, which must all pass.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/core/persistence.hpp>

#include "tests/support/test_paths.hpp"
#include "vision/input_limits.hpp"
#include "vision/nesting_depth.hpp"

namespace procam::vision {
namespace {

int yaml(const std::string& text) {
  return scanYamlNesting(text, 1000).depth;
}
int json(const std::string& text, bool escaped_keys = false) {
  return scanJsonNesting(text, 1000, escaped_keys).depth;
}
int xml(const std::string& text) {
  return scanXmlNesting(text, 1000).depth;
}
std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

TEST(YamlNesting, CountsWhatOpenCvWrites) {
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "camera"
     << "{"
     << "camera_matrix" << cv::Mat::eye(3, 3, CV_64F) << "}";
  fs << "list"
     << "["
     << "{"
     << "a" << 1 << "}"
     << "]";
  const std::string text = fs.releaseAndGetString();
  // camera > camera_matrix (a map) > data (a list); list > map.
  EXPECT_EQ(yaml(text), 4) << text;
}

TEST(YamlNesting, FlowAndBlockLevels) {
  EXPECT_EQ(yaml("%YAML:1.0\n---\na: 1\n"), 1);
  EXPECT_EQ(yaml("a: [1, [2, [3]]]\n"), 4);
  EXPECT_EQ(yaml("a:\n  b:\n    - c\n    - d: {e: 1}\n"), 5);
  EXPECT_EQ(yaml("- - - - x\n"), 4);
  EXPECT_EQ(yaml("a: b: c: d\n"), 3);  // OpenCV nests a map at every ':'
  EXPECT_EQ(yaml("a:[1, [2]]\n"), 3);  // and opens a flow after a ':' without a space
  EXPECT_EQ(yaml("key:\n- a\n- [b]\nnext: 1\n"), 3);
  EXPECT_EQ(yaml("a: !!opencv-matrix\n   rows: 1\n   data: [ 1.,\n      2. ]\n"), 3);
  EXPECT_EQ(yaml("%YAML:1.0\n---\n" + repeat("[", 100) + repeat("]", 100)), 100);
  EXPECT_EQ(yaml(repeat("{a: ", 50) + "1" + repeat("}", 50)), 50);
}

TEST(YamlNesting, QuotesCommentsAndTextHideNothingOpenCvReads) {
  EXPECT_EQ(yaml("a: \"[[[[\"\nb: '{{{{'\n"), 1);
  EXPECT_EQ(yaml("a: 'it''s [' \n"), 1);
  EXPECT_EQ(yaml("a: x # [[[[\n"), 1);
  EXPECT_EQ(yaml("a: foo[1\nb: [2]\n"), 2);  // '[' inside plain text opens nothing
  EXPECT_EQ(yaml("a: [x[1, 2]\nb: [[3]]\n"), 3);
  EXPECT_EQ(yaml("text: |\n  [[[[\n  - - -\nb: 1\n"), 1);
}

TEST(YamlNesting, KeysAreReadAsOpenCvReadsThem) {
  // A block or flow key runs to the first ':' of its line, quotes or not: what follows is a
  // value, and OpenCV recurses into it.
  EXPECT_EQ(yaml("a: 1\n\"b: [[[[\": 2\n"), 5);
  EXPECT_EQ(yaml("{\"k: [[[[\": 1}\n"), 5);
  // A list after ", ]" ends without its bracket, which closes the list around it.
  EXPECT_EQ(yaml("a: [[1, ], 2]\nb: [[[x]]]\n"), 4);
}

TEST(YamlNesting, AfterADocumentAsOpenCvReadsOn) {
  // Three characters are skipped after a finished root, then "---" starts the next one.
  EXPECT_EQ(yaml("a: 1\n...\n---\n[[[[x]]]]\n"), 4);
  EXPECT_EQ(yaml("[1] xyz--- [[[[[x]]]]]\n"), 5);
  // In a root list, "---" at column 0 is three nested lists.
  EXPECT_EQ(yaml("- a\n---\n   - b\n"), 4);
  // Directives are skipped only before the first "---": after it '%' is text, here a key.
  EXPECT_EQ(yaml("---\n%a: [[[1]]]\n"), 4);
}

TEST(YamlNesting, StopsPastTheLimitAndNamesTheLine) {
  const auto flow = scanYamlNesting("%YAML:1.0\n---\na:\n  " + std::string(100000, '['), 64);
  EXPECT_TRUE(flow.tooDeep());
  EXPECT_EQ(flow.depth, 65);
  EXPECT_EQ(flow.line, 4);
  const auto block = scanYamlNesting("a: 1\nb:\n" + repeat("- ", 100000) + "x\n", 64);
  EXPECT_EQ(block.line, 3);
  const auto maps = scanYamlNesting(repeat("a: ", 100000) + "x\n", 64);
  EXPECT_TRUE(maps.tooDeep());
  const auto fine = scanYamlNesting(repeat("[", 64) + repeat("]", 64), 64);
  EXPECT_FALSE(fine.tooDeep());
  EXPECT_EQ(fine.depth, 64);
}

TEST(YamlNesting, FindsTheDocumentOpenCvWouldLoopOn) {
  const auto s = scanYamlNesting("%YAML:1.0\n---\na: 1\n...\n- b\n", 64);
  EXPECT_EQ(s.stall_line, 5);
  EXPECT_EQ(scanYamlNesting("a: 1\n...\n---\n- b\n", 64).stall_line, 0);
}

// A megabyte line of flow entries without ':' (each would scan to the line's end for its key)
// and of plain values: linear, not quadratic.
TEST(YamlNesting, LongLinesTakeLinearTime) {
  EXPECT_EQ(yaml("a: {" + repeat("x, ", 400000) + "}\n"), 2);
  EXPECT_EQ(yaml("a: [" + repeat("x, ", 400000) + "]\n"), 2);
  EXPECT_EQ(yaml(repeat("- x\n", 200000)), 1);
  EXPECT_EQ(json("[" + repeat("1, ", 400000) + "1]"), 1);
  EXPECT_EQ(xml("<s>" + repeat("<a/>", 200000) + "</s>"), 1);
}

TEST(YamlNesting, MalformedTextEnds) {
  for (const std::string& text :
       {std::string("\x01\x02:\t[\r"), std::string("'"), std::string("\"\\"), std::string("a: |"),
        std::string("{"), std::string("[,,,]]]]}}}"), std::string("- \n-\n- - -"),
        std::string(": : :"), std::string("{a"), std::string("\xEF\xBB\xBF- [")})
    EXPECT_LE(yaml(text), 3) << text;
}

TEST(JsonNesting, CountsBracketsWhereValuesStart) {
  EXPECT_EQ(json("{\"a\": [1, {\"b\": []}]}"), 4);
  EXPECT_EQ(json("{\"a\": \"[[[[\", \"b\": 1}"), 1);
  EXPECT_EQ(json("{/* [[[[ */ \"a\": 1 // [[[\n}"), 1);
  EXPECT_EQ(json(repeat("[", 200)), 200);
}

TEST(JsonNesting, KeysEndWhereTheGuardedParserEndsThem) {
  // OpenCV ends a key at its first '"': the backslash is the key's, and the list is a value.
  EXPECT_EQ(json("{\"a\\\": [[[1]]]}"), 4);
  // tinygltf's parser reads the escape: the brackets are inside the key.
  EXPECT_EQ(json("{\"a\\\": [[[1]]]\": 2}", true), 1);
}

TEST(JsonNesting, StopsPastTheLimit) {
  const auto s = scanJsonNesting("{\n\"a\": " + std::string(100000, '['), 64, false);
  EXPECT_TRUE(s.tooDeep());
  EXPECT_EQ(s.line, 2);
}

TEST(XmlNesting, CountsTagsNotCommentsOrAttributes) {
  EXPECT_EQ(xml("<?xml version=\"1.0\"?>\n<opencv_storage>\n<a><b>1</b></a>\n</opencv_storage>"),
            3);
  EXPECT_EQ(xml("<?xml?><s><!-- <a><a><a> --><a x=\"<b><b>\" y='>'>1</a></s>"), 2);
  EXPECT_EQ(xml("<s><e/><e/><e/></s>"), 1);
  EXPECT_EQ(xml("<!DOCTYPE x [<!ELEMENT a (b)>]><s>1</s>"), 1);
}

TEST(XmlNesting, StopsPastTheLimitAndNamesTheLine) {
  const auto s = scanXmlNesting(
      "<?xml version=\"1.0\"?>\n<opencv_storage>\n" + repeat("<a>", 50000) + repeat("</a>", 50000),
      64);
  EXPECT_TRUE(s.tooDeep());
  EXPECT_EQ(s.line, 3);
}

// Every YAML, JSON and XML file of the repository and the shared sample's calibration nest well
// within the bound.
TEST(Nesting, RepositoryAndSampleFilesPass) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  for (const char* dir : {"hw", "tests"})
    for (const auto& e : fs::recursive_directory_iterator(test::sourceDir() / dir))
      if (e.is_regular_file() && (e.path().extension() == ".yaml" ||
                                  e.path().extension() == ".yml" || e.path().extension() == ".xml"))
        files.push_back(e.path());
  if (auto shared = test::sharedDir()) {
    const fs::path sample = *shared / "datasets/procam-calibration-sample/calibration_result.xml";
    if (fs::exists(sample)) files.push_back(sample);
  }
  ASSERT_GE(files.size(), 10u);
  for (const auto& f : files) {
    if (f.string().find("bad_inputs") != std::string::npos) continue;  // bad on purpose
    std::ifstream in(f, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    const auto syntax = f.extension() == ".xml" ? NestedSyntax::kXml : NestedSyntax::kYaml;
    const auto s = scanNesting(text.str(), syntax, kMaxNestingDepth);
    EXPECT_FALSE(s.tooDeep()) << f;
    EXPECT_LE(s.depth, 8) << f;
    EXPECT_EQ(s.stall_line, 0) << f;
  }
}

}  // namespace
}  // namespace procam::vision
