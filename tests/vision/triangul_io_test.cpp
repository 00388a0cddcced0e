// Writing point maps, depth and PLY (label unit).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "vision/triangulation_io.hpp"

namespace procam::vision {
namespace {

namespace fs = std::filesystem;

class TriangulIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("procam_triangul_io_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    points_ = cv::Mat(4, 5, CV_32FC3);
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 5; ++x) points_.at<cv::Vec3f>(y, x) = {float(x), float(y), 1000.f + x};
    const float nan = std::numeric_limits<float>::quiet_NaN();
    points_.at<cv::Vec3f>(1, 2) = {nan, nan, nan};
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  cv::Mat points_;
};

TEST_F(TriangulIo, TiffsRoundTripWithNaN) {
  ASSERT_TRUE(writePointMapTiff(dir_ / "points.tiff", points_));
  ASSERT_TRUE(writeDepthTiff(dir_ / "depth.tiff", points_));
  const cv::Mat p = cv::imread((dir_ / "points.tiff").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat d = cv::imread((dir_ / "depth.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(p.type(), CV_32FC3);
  ASSERT_EQ(d.type(), CV_32FC1);
  EXPECT_EQ(p.at<cv::Vec3f>(3, 4), points_.at<cv::Vec3f>(3, 4));
  EXPECT_TRUE(std::isnan(p.at<cv::Vec3f>(1, 2)[0]));
  EXPECT_EQ(d.at<float>(2, 3), 1003.f);
  EXPECT_TRUE(std::isnan(d.at<float>(1, 2)));
}

TEST_F(TriangulIo, PlyHoldsTheValidPointsWithExtras) {
  cv::Mat colour(points_.size(), CV_8UC3, cv::Scalar(10, 20, 30));  // BGR
  cv::Mat gap(points_.size(), CV_32F, cv::Scalar(0.25));
  PlyExtras extras;
  extras.colour = &colour;
  extras.ray_gap = &gap;
  auto n = writePly(dir_ / "cloud.ply", points_, extras);
  ASSERT_TRUE(n) << n.error();
  EXPECT_EQ(*n, 19u);
  std::ifstream in(dir_ / "cloud.ply", std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  const auto end = all.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = all.substr(0, end);
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("element vertex 19"), std::string::npos);
  EXPECT_NE(header.find("property float ray_gap"), std::string::npos);
  const std::size_t rec = 12 + 3 + 4;
  ASSERT_EQ(all.size() - end - 11, 19 * rec);
  float xyz[3];
  std::memcpy(xyz, all.data() + end + 11, 12);
  EXPECT_EQ(xyz[2], 1000.f);
  EXPECT_EQ(static_cast<unsigned char>(all[end + 11 + 12]), 30);  // red first
}

TEST_F(TriangulIo, WrongInputsWriteNothing) {
  cv::Mat wrong(4, 5, CV_32FC1);
  EXPECT_FALSE(writePointMapTiff(dir_ / "p.tiff", wrong));
  EXPECT_FALSE(writePly(dir_ / "c.ply", wrong));
  cv::Mat small(2, 2, CV_8UC3);
  PlyExtras extras;
  extras.colour = &small;
  auto r = writePly(dir_ / "c.ply", points_, extras);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().find("colour"), std::string::npos) << r.error();
  EXPECT_FALSE(writePly(dir_ / "no_such_dir" / "c.ply", points_));
  EXPECT_TRUE(fs::is_empty(dir_));
}

}  // namespace
}  // namespace procam::vision
