// The layer table holds for the real tree, and the checker is shown to fail on synthetic trees:
// a checker that never fails would pass the real tree just the same.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "tests/layering/layer_table.hpp"
#include "tests/support/test_paths.hpp"

namespace procam::layering {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

constexpr const char* kTable = R"(# synthetic

<!-- layers:begin -->
| folder | CMake target | may include |
|---|---|---|
| `sched/` | `procam_sched` | the C++ standard library only |
| `vision/` | `procam_vision` | OpenCV |
| `drivers/` | `procam_drivers` | `sched/` |
| `hw/` | `procam_hw` | `drivers/`, `sched/` |
| `hw/sim/` | `procam_hw_sim` | `hw/`, `drivers/`, `sched/` |
| `tests/` | (tests) | everything |
<!-- layers:end -->
)";

// A repository in a temporary folder, removed again when the test ends.
class TempTree {
 public:
  TempTree()
      : root_(fs::temp_directory_path() /
              ("procam_layering_" + std::to_string(::getpid()) + "_" +
               testing::UnitTest::GetInstance()->current_test_info()->name())) {
    fs::remove_all(root_);
    fs::create_directories(root_);
    write("docs/ARCHITECTURE.md", kTable);
  }
  ~TempTree() {
    std::error_code ec;
    fs::remove_all(root_, ec);
  }

  void write(const std::string& path, const std::string& text) {
    fs::create_directories((root_ / path).parent_path());
    std::ofstream(root_ / path) << text;
  }

  const fs::path& root() const { return root_; }

  // The messages of checkLayers under the tree's own docs/ARCHITECTURE.md.
  std::vector<std::string> violations() const {
    const auto table = readLayerTable(root_ / "docs/ARCHITECTURE.md");
    if (!table) return {"table error: " + table.error()};
    std::vector<std::string> out;
    for (const auto& v : checkLayers(root_, *table)) out.push_back(v.message);
    return out;
  }

 private:
  fs::path root_;
};

TEST(LayerTable, ParsesFolderTargetAndMayInclude) {
  const auto table = parseLayerTable(kTable, "t.md");
  ASSERT_TRUE(table) << table.error();
  ASSERT_EQ(table->rows.size(), 6u);
  EXPECT_EQ(table->rows[0].folder, "sched/");
  EXPECT_EQ(table->rows[0].target, "`procam_sched`");
  EXPECT_THAT(table->rows[0].may_include, IsEmpty());  // free text: no folder of ours
  EXPECT_THAT(table->rows[1].may_include, IsEmpty());  // "OpenCV"
  EXPECT_THAT(table->rows[4].may_include, ElementsAre("hw/", "drivers/", "sched/"));
  EXPECT_FALSE(table->rows[4].everything);
  EXPECT_EQ(table->rows[5].target, "(tests)");
  EXPECT_TRUE(table->rows[5].everything);
  EXPECT_EQ(table->rows[5].line, 11);
}

TEST(LayerTable, ExtraColumnsAndTextAroundTheMarkersAreIgnored) {
  const auto table = parseLayerTable(
      "| `x/` | not | this one |\n<!-- layers:begin -->\n| folder | target | may | what |\n"
      "|:--|--|--|--|\n| `sched/` | `s` | nothing | clocks, `plans` |\n\n"
      "| `drivers/` | `d` | `sched/` | devices |\n<!-- layers:end -->\n| `y/` | | |\n",
      "t.md");
  ASSERT_TRUE(table) << table.error();
  ASSERT_EQ(table->rows.size(), 2u);
  EXPECT_THAT(table->rows[0].may_include, IsEmpty());
  EXPECT_THAT(table->rows[1].may_include, ElementsAre("sched/"));
}

TEST(LayerTable, MissingMarkersAreAnError) {
  const auto no_begin = parseLayerTable("| `sched/` | `s` | x |\n", "t.md");
  ASSERT_FALSE(no_begin);
  EXPECT_THAT(no_begin.error(), HasSubstr("t.md: no <!-- layers:begin --> line"));
  const auto no_end = parseLayerTable("\n<!-- layers:begin -->\n|a|b|c|\n|-|-|-|\n", "t.md");
  ASSERT_FALSE(no_end);
  EXPECT_THAT(no_end.error(), HasSubstr("t.md:2: <!-- layers:begin --> without a"));
}

TEST(LayerTable, FolderNotInBackticksIsAnError) {
  const auto table = parseLayerTable(
      "<!-- layers:begin -->\n|a|b|c|\n|-|-|-|\n| sched/ | `s` | x |\n<!-- layers:end -->\n",
      "t.md");
  ASSERT_FALSE(table);
  EXPECT_THAT(table.error(), HasSubstr("t.md:4: first column 'sched/' must be one folder in "
                                       "backticks with a trailing slash"));
}

TEST(LayerTable, MayIncludeAFolderWithoutARowIsAnError) {
  const auto table = parseLayerTable(
      "<!-- layers:begin -->\n|a|b|c|\n|-|-|-|\n| `drivers/` | `d` | `sched/`, `vison/` |\n"
      "| `sched/` | `s` | x |\n<!-- layers:end -->\n",
      "t.md");
  ASSERT_FALSE(table);
  EXPECT_EQ(table.error(), "t.md:4: `drivers/` may include `vison/`, which has no row");
}

TEST(LayerTable, UnreadableFileIsAnError) {
  const auto table = readLayerTable("/nonexistent/ARCHITECTURE.md");
  ASSERT_FALSE(table);
  EXPECT_EQ(table.error(), "/nonexistent/ARCHITECTURE.md: cannot be read");
}

TEST(LayerTable, TheLongestFolderPrefixWins) {
  const auto table = parseLayerTable(kTable, "t.md");
  ASSERT_TRUE(table) << table.error();
  EXPECT_EQ(table->rowFor("hw/sim/x.cpp")->folder, "hw/sim/");
  EXPECT_EQ(table->rowFor("hw/x.cpp")->folder, "hw/");
  EXPECT_EQ(table->rowFor("hw/simple.cpp")->folder, "hw/");
  EXPECT_EQ(table->rowFor("schedule/x.cpp"), nullptr);
}

TEST(CheckLayers, UpwardIncludeIsReportedWithFileAndLine) {
  TempTree tree;
  tree.write("drivers/gpio.hpp", "#pragma once\n");
  tree.write("sched/clock.hpp",
             "#pragma once\n#include <vector>\n  #  include \"drivers/gpio.hpp\"\n");
  EXPECT_THAT(tree.violations(),
              ElementsAre("sched/clock.hpp:3: includes \"drivers/gpio.hpp\" (drivers/), which "
                          "sched/ may not include (may include: no folder of ours)"));
}

TEST(CheckLayers, ViolationNamesBothFolders) {
  TempTree tree;
  tree.write("drivers/gpio.hpp", "#pragma once\n");
  tree.write("sched/clock.hpp", "#include \"drivers/gpio.hpp\"\n");
  const auto table = parseLayerTable(kTable, "t.md");
  ASSERT_TRUE(table) << table.error();
  const auto found = checkLayers(tree.root(), *table);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].file, "sched/clock.hpp");
  EXPECT_EQ(found[0].line, 1);
  EXPECT_EQ(found[0].included, "drivers/gpio.hpp");
  EXPECT_EQ(found[0].from_folder, "sched/");
  EXPECT_EQ(found[0].to_folder, "drivers/");
}

TEST(CheckLayers, SidewaysIncludeIsReported) {
  TempTree tree;
  tree.write("vision/decoder.hpp", "#pragma once\n");
  tree.write("sched/plan.cpp", "#include \"vision/decoder.hpp\"\n");
  tree.write("hw/sim/office.hpp", "#pragma once\n");
  tree.write("drivers/camera.cpp", "// camera\n#include \"hw/sim/office.hpp\"\n");
  EXPECT_THAT(tree.violations(),
              ElementsAre("drivers/camera.cpp:2: includes \"hw/sim/office.hpp\" (hw/sim/), which "
                          "drivers/ may not include (may include: sched/)",
                          "sched/plan.cpp:1: includes \"vision/decoder.hpp\" (vision/), which "
                          "sched/ may not include (may include: no folder of ours)"));
}

TEST(CheckLayers, AllowedIncludesAreNotReported) {
  TempTree tree;
  tree.write("sched/clock.hpp", "#pragma once\n");
  tree.write("sched/clock.cpp", "#include \"sched/clock.hpp\"\n");   // the same row
  tree.write("drivers/gpio.cpp", "#include \"sched/clock.hpp\"\n");  // listed
  tree.write("tests/sched/clock_test.cpp",
             "#include \"drivers/gpio.cpp\"\n#include \"hw/sim/office.hpp\"\n");  // everything
  tree.write("hw/sim/office.hpp", "#include \"sched/clock.hpp\"\n");
  EXPECT_THAT(tree.violations(), IsEmpty());
}

TEST(CheckLayers, LongestPrefixDecidesMembership) {
  TempTree tree;
  tree.write("hw/unit.hpp", "#pragma once\n");
  tree.write("hw/sim/office.cpp", "#include \"hw/unit.hpp\"\n");  // hw/sim/ may include hw/
  tree.write("hw/unit.cpp", "#include \"hw/sim/office.cpp\"\n");  // hw/ may not include hw/sim/
  EXPECT_THAT(tree.violations(),
              ElementsAre("hw/unit.cpp:1: includes \"hw/sim/office.cpp\" (hw/sim/), which hw/ "
                          "may not include (may include: drivers/, sched/)"));
}

TEST(CheckLayers, QuotedSystemHeaderIsIgnored) {
  TempTree tree;
  tree.write("sched/clock.cpp", "#include \"httplib.h\"\n#include \"opencv2/core.hpp\"\n");
  EXPECT_THAT(tree.violations(), IsEmpty());
}

TEST(CheckLayers, IncludeBesideTheIncluderIsResolvedThere) {
  TempTree tree;
  tree.write("hw/sim/office.hpp", "#pragma once\n");
  tree.write("hw/unit.hpp", "#pragma once\n");
  tree.write("hw/unit.cpp", "#include \"unit.hpp\"\n#include \"sim/office.hpp\"\n");
  EXPECT_THAT(tree.violations(),
              ElementsAre("hw/unit.cpp:2: includes \"sim/office.hpp\" (hw/sim/), which hw/ may "
                          "not include (may include: drivers/, sched/)"));
}

TEST(CheckLayers, DotDotIncludeIsReported) {
  TempTree tree;
  tree.write("sched/clock.hpp", "#pragma once\n");
  tree.write("drivers/gpio.cpp", "#include \"../sched/clock.hpp\"\n#include \"../nowhere.hpp\"\n");
  EXPECT_THAT(tree.violations(),
              ElementsAre("drivers/gpio.cpp:1: includes \"../sched/clock.hpp\", a path that goes "
                          "up: include it by its path from the repository root",
                          "drivers/gpio.cpp:2: includes \"../nowhere.hpp\", a path that goes up: "
                          "include it by its path from the repository root"));
}

TEST(CheckLayers, FileInNoRowIsReported) {
  TempTree tree;
  tree.write("tools/gen.cpp", "#include \"sched/clock.hpp\"\n");
  tree.write("main.cpp", "int main() {}\n");
  tree.write("tools/README.md", "not a source file\n");
  EXPECT_THAT(tree.violations(),
              ElementsAre("main.cpp: not in the layer table (add a row for its folder)",
                          "tools/gen.cpp: not in the layer table (add a row for its folder)"));
}

TEST(CheckLayers, BuildAndDotFoldersAreNotScanned) {
  TempTree tree;
  tree.write("build/gen.cpp", "x\n");
  tree.write("build-asan/gen.cpp", "x\n");
  tree.write("out/gen.cpp", "x\n");
  tree.write(".git/hook.cpp", "x\n");
  tree.write("sched/.cache/x.hpp", "x\n");
  tree.write("elsewhere/CMakeCache.txt", "\n");
  tree.write("elsewhere/gen.cpp", "x\n");
  tree.write("sched/build/x.cpp", "#include \"vision/x.hpp\"\n");  // below the top: scanned
  tree.write("vision/x.hpp", "#pragma once\n");
  EXPECT_THAT(tree.violations(),
              ElementsAre("sched/build/x.cpp:1: includes \"vision/x.hpp\" (vision/), which "
                          "sched/ may not include (may include: no folder of ours)"));
}

// The real tree against the real table (or the file PROCAM_LAYER_TABLE names, for trying a
// table out before it goes into docs/ARCHITECTURE.md).
TEST(RealTree, NoIncludeCrossesALayer) {
  const fs::path root = test::sourceDir();
  const char* override_table = std::getenv("PROCAM_LAYER_TABLE");
  const fs::path table_file =
      override_table ? fs::path(override_table) : root / "docs/ARCHITECTURE.md";
  ASSERT_TRUE(fs::is_directory(root / "sched")) << root << " is not the repository root";
  const auto table = readLayerTable(table_file);
  ASSERT_TRUE(table) << "the layer table cannot be read:\n" << table.error();
  const auto found = checkLayers(root, *table);
  std::string report;
  for (const auto& v : found) report += v.message + "\n";
  EXPECT_TRUE(found.empty()) << found.size() << " include(s) break the layer table in "
                             << table_file.string() << ":\n"
                             << report;
}

}  // namespace
}  // namespace procam::layering
