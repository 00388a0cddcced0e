// procam patterns / procam decode run as a user runs them: outputs, exit codes, and that a failed
// run names the problem and writes nothing.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include "vision/code_pattern.hpp"
#include "vision/map_io.hpp"

namespace procam::vision {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  int code = -1;
  std::string output;  // stdout and stderr
};

Outcome run(const std::string& args) {
  const std::string cmd = std::string(PROCAM_EXECUTABLE) + " " + args + " 2>&1";
  Outcome r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, pipe)) r.output += buf;
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string bytesOf(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class CliTest : public testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("procam_cli_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    const Outcome p = run("patterns --proj 64x32 --layout refs-pairs --out " + dir("pat"));
    ASSERT_EQ(p.code, 0) << p.output;
  }
  void TearDown() override { fs::remove_all(root_); }
  std::string dir(const std::string& name) const { return (root_ / name).string(); }
  // A copy of the generated patterns to damage.
  std::string copyOfPatterns(const std::string& name) const {
    fs::copy(root_ / "pat", root_ / name);
    fs::remove(root_ / name / "sequence.yaml");
    return dir(name);
  }
  void expectNothingWritten(const std::string& out) const {
    EXPECT_FALSE(fs::exists(out) && !fs::is_empty(out)) << out << " has files";
  }
  fs::path root_;
};

TEST_F(CliTest, HelpWorks) {
  for (const char* cmd : {"patterns --help", "decode --help"}) {
    const Outcome r = run(cmd);
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_NE(r.output.find("usage:"), std::string::npos) << r.output;
  }
}

TEST_F(CliTest, PatternsThenDecodeRoundTrip) {
  EXPECT_TRUE(fs::exists(root_ / "pat" / "pattern_00.png"));
  EXPECT_TRUE(fs::exists(root_ / "pat" / "sequence.yaml"));
  const std::string out = dir("maps");
  const Outcome r = run("decode --images " + dir("pat") + " --layout " + dir("pat") +
                        "/sequence.yaml --out " + out);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("valid: 100.00%"), std::string::npos) << r.output;
  for (const char* f : {"col.tiff", "row.tiff", "mask.png", "confidence.tiff"})
    EXPECT_TRUE(fs::exists(fs::path(out) / f)) << f;
  auto col = readMap(fs::path(out) / "col.tiff");
  auto row = readMap(fs::path(out) / "row.tiff");
  ASSERT_TRUE(col && row);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) {
      ASSERT_EQ(col->at<float>(y, x), static_cast<float>(x));
      ASSERT_EQ(row->at<float>(y, x), static_cast<float>(y));
    }
  // The preset with explicit code options names the same code as the sequence file, so every
  // output must be the same to the byte. Sub-pixel refinement must not move these maps either:
  // on the patterns themselves every edge lies halfway between two pixels.
  const Outcome again = run("decode --images " + dir("pat") +
                            " --layout refs-pairs --proj 64x32 --out " + dir("maps2"));
  ASSERT_EQ(again.code, 0) << again.output;
  const Outcome refined = run("decode --images " + dir("pat") +
                              " --layout refs-pairs --proj 64x32 --subpixel --out " + dir("maps3"));
  ASSERT_EQ(refined.code, 0) << refined.output;
  for (const char* f : {"col.tiff", "row.tiff", "mask.png", "confidence.tiff"}) {
    const std::string first = bytesOf(fs::path(out) / f);
    EXPECT_FALSE(first.empty()) << f;
    EXPECT_TRUE(bytesOf(root_ / "maps2" / f) == first) << f << " differs from the preset's";
    EXPECT_TRUE(bytesOf(root_ / "maps3" / f) == first) << f << " differs with --subpixel";
  }
}

// The set with complements decoded as a plain code (the complements skipped by the layout) gives
// the same maps on the generated patterns, and decode.yml records every number the run used.
TEST_F(CliTest, SkippedComplementsAndTheSummaryFile) {
  const Outcome pairs =
      run("decode --images " + dir("pat") + " --layout refs-pairs --proj 64x32 --out " + dir("a"));
  ASSERT_EQ(pairs.code, 0) << pairs.output;
  const Outcome plain = run("decode --images " + dir("pat") +
                            " --layout white,black,cols:pairs-skip,rows:pairs-skip --proj 64x32 "
                            "--black-threshold 12 --white-threshold 3 --relative-margin 0.25 "
                            "--out " +
                            dir("b"));
  ASSERT_EQ(plain.code, 0) << plain.output;
  EXPECT_NE(plain.output.find("black threshold 12, white threshold 3, relative margin 0.25"),
            std::string::npos)
      << plain.output;
  for (const char* f : {"col.tiff", "row.tiff", "mask.png"})
    EXPECT_TRUE(bytesOf(root_ / "a" / f) == bytesOf(root_ / "b" / f)) << f;
  cv::FileStorage fs((root_ / "b" / "decode.yml").string(), cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<std::string>(fs["command"]), "decode");
  EXPECT_EQ(static_cast<std::string>(fs["layout"]), "white,black,cols:pairs-skip,rows:pairs-skip");
  EXPECT_EQ(static_cast<int>(fs["frames"]), 24);
  EXPECT_EQ(static_cast<int>(fs["proj_width"]), 64);
  EXPECT_EQ(static_cast<int>(fs["bits_cols"]), 6);
  EXPECT_EQ(static_cast<int>(fs["bits_rows"]), 5);
  EXPECT_EQ(static_cast<int>(fs["step"]), 1);
  EXPECT_EQ(static_cast<double>(fs["black_threshold"]), 12.0);
  EXPECT_EQ(static_cast<double>(fs["white_threshold"]), 3.0);
  EXPECT_EQ(static_cast<double>(fs["relative_margin"]), 0.25);
  EXPECT_EQ(static_cast<double>(fs["valid_fraction"]), 1.0);
  EXPECT_EQ(static_cast<int>(fs["valid_pixels"]), 64 * 32);
  EXPECT_GE(static_cast<double>(fs["total_ms"]), static_cast<double>(fs["decode_ms"]));
}

TEST_F(CliTest, BadInputNamesTheProblemAndWritesNothing) {
  struct Case {
    std::string what, args, expect;
  };
  const std::string missing = copyOfPatterns("missing");
  fs::remove(fs::path(missing) / "pattern_07.png");
  const std::string mixed = copyOfPatterns("mixed");
  cv::imwrite(mixed + "/pattern_03.png", cv::Mat(33, 64, CV_8U, cv::Scalar(0)));
  const std::string depth = copyOfPatterns("depth");
  fs::remove(fs::path(depth) / "pattern_05.png");
  cv::imwrite(depth + "/pattern_05.tiff", cv::Mat(32, 64, CV_32F, cv::Scalar(0.5)));
  const std::string truncated = copyOfPatterns("truncated");
  fs::resize_file(fs::path(truncated) / "pattern_09.png", 40);
  const std::string extra = copyOfPatterns("extra");
  fs::copy_file(fs::path(extra) / "pattern_01.png", fs::path(extra) / "pattern_99.png");

  const std::string code = " --layout refs-pairs --proj 64x32 --out ";
  const Case cases[] = {
      {"missing frame", "decode --images " + missing + code + dir("o1"), "23 images, expected 24"},
      {"extra frame", "decode --images " + extra + code + dir("o2"), "25 images, expected 24"},
      {"mixed sizes", "decode --images " + mixed + code + dir("o3"), "pattern_03.png: 64x33"},
      {"unsupported depth", "decode --images " + depth + code + dir("o4"), "32-bit float"},
      {"truncated file", "decode --images " + truncated + code + dir("o5"), "pattern_09.png"},
      {"no such folder", "decode --images " + dir("nope") + code + dir("o6"), "not a folder"},
      {"bad size",
       "decode --images " + dir("pat") + " --layout opencv --proj 64by32 --out " + dir("o7"),
       "WIDTHxHEIGHT"},
      {"bad layout",
       "decode --images " + dir("pat") + " --layout cols,sideways --proj 64x32 --out " + dir("o8"),
       "sideways"},
      {"no projector", "decode --images " + dir("pat") + " --layout opencv --out " + dir("o9"),
       "--proj"},
      {"bad patterns step", "patterns --proj 64x32 --step 0 --out " + dir("o10"), "--step"},
  };
  for (const Case& c : cases) {
    const Outcome r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.what << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.what << ": " << r.output;
    const auto out = c.args.substr(c.args.rfind(' ') + 1);
    expectNothingWritten(out);
  }
}

}  // namespace
}  // namespace procam::vision
