// The shared sample's loader (tests/vision/calib_sample.hpp): only a sample that is not there skips
// the data tests; one that is there but damaged or incomplete fails them, naming what is wrong.
#include "tests/vision/calib_sample.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "tests/support/temp_dir.hpp"

namespace procam::vision::test {
namespace {

namespace fs = std::filesystem;

// A pose folder of `frames` small grey captures named as the sample names them.
void writePose(const fs::path& dir, int frames) {
  fs::create_directories(dir);
  const cv::Mat grey(16, 16, CV_8U, cv::Scalar(128));
  for (int i = 0; i < frames; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "graycode_%02d.png", i);
    ASSERT_TRUE(cv::imwrite((dir / name).string(), grey));
  }
}

std::string errorOf(const fs::path& shared) {
  const auto r = readSharedSample(shared);
  EXPECT_FALSE(r) << "a damaged sample was accepted";
  return r ? std::string() : r.error();
}

TEST(CalibSample, AbsentSampleIsNoSample) {
  const auto none = readSharedSample(std::nullopt);
  ASSERT_TRUE(none) << none.error();
  EXPECT_FALSE(*none);
  procam::test::TempDir tmp;
  fs::create_directories(tmp.path() / "datasets");
  const auto absent = readSharedSample(tmp.path());
  ASSERT_TRUE(absent) << absent.error();
  EXPECT_FALSE(*absent);
}

TEST(CalibSample, MissingPoseFolderIsAnError) {
  procam::test::TempDir tmp;
  fs::create_directories(tmp.path() / "datasets" / kSampleFolder);
  const std::string e = errorOf(tmp.path());
  EXPECT_NE(e.find("damaged or incomplete"), std::string::npos) << e;
  EXPECT_NE(e.find("capture_0: not a folder"), std::string::npos) << e;
}

TEST(CalibSample, PoseWithoutItsFortyTwoFramesIsAnError) {
  procam::test::TempDir tmp;
  writePose(tmp.path() / "datasets" / kSampleFolder / "capture_0", 41);
  const std::string e = errorOf(tmp.path());
  EXPECT_NE(e.find("capture_0: 41 images, expected 42"), std::string::npos) << e;
}

TEST(CalibSample, UnreadableFrameIsAnErrorNamingIt) {
  procam::test::TempDir tmp;
  const fs::path pose = tmp.path() / "datasets" / kSampleFolder / "capture_0";
  writePose(pose, 42);
  fs::resize_file(pose / "graycode_17.png", 40);
  const std::string e = errorOf(tmp.path());
  EXPECT_NE(e.find("graycode_17.png"), std::string::npos) << e;
}

}  // namespace
}  // namespace procam::vision::test
