// procam model and procam register as a user runs them: outputs, summaries, exit codes, and
// nothing written on bad input.
#include <gtest/gtest.h>

#include <filesystem>

#include "tests/support/run_command.hpp"
#include "vision/mesh.hpp"
#include "vision/ply_io.hpp"
#include "vision/triangulation_io.hpp"

namespace procam::vision {
namespace {

namespace fs = std::filesystem;
const std::string kProcam = PROCAM_BIN;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// An organised map of a tilted wall 2 m away, as a 160x120 camera with f = 200 px sees it.
cv::Mat wallPoints() {
  cv::Mat points(120, 160, CV_32FC3);
  for (int y = 0; y < points.rows; ++y)
    for (int x = 0; x < points.cols; ++x) {
      const double rx = (x - 80) / 200.0, ry = (y - 60) / 200.0;
      const double z = 2000.0 / (1.0 - 0.3 * rx);  // the plane z = 2000 + 0.3 x
      points.at<cv::Vec3f>(y, x) =
          cv::Vec3f(static_cast<float>(rx * z), static_cast<float>(ry * z), static_cast<float>(z));
    }
  return points;
}

// A corner of two walls and a box, seen from a camera at the origin (which lies on none of the
// surfaces, as a real camera never does, so normals orient consistently): enough structure for
// ICP to be well posed.
PointCloud cornerCloud(cv::Vec3f shift) {
  shift += cv::Vec3f(500.f, -300.f, 2000.f);
  PointCloud c;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) {
      c.points.push_back(cv::Vec3f(i * 10.f, j * 10.f, 0.f) + shift);
      c.points.push_back(cv::Vec3f(0.f, j * 10.f, i * 10.f) + shift);
      if (i < 20 && j < 20)
        c.points.push_back(cv::Vec3f(200.f + i * 5, 200.f + j * 5, 100.f) + shift);
    }
  return c;
}

TEST(ModelCli, SimplifiesAWallAndReportsTheFigures) {
  const fs::path dir = freshDir("model_cli");
  ASSERT_TRUE(writePointMapTiff(dir / "points.tiff", wallPoints()));
  const auto r = test::runCommand(kProcam + " model --points " + (dir / "points.tiff").string() +
                                  " --epsilon 1mm --out " + (dir / "mesh.ply").string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("19200"), std::string::npos) << r.out;  // points in
  auto mesh = readPly(dir / "mesh.ply");
  ASSERT_TRUE(mesh) << mesh.error();
  EXPECT_GT(mesh->faces.size(), 0u);
  EXPECT_LT(mesh->cloud.size(), 19200u / 10);  // a plane: at least 90% of points eliminated
}

TEST(ModelCli, BadInputWritesNothing) {
  const fs::path dir = freshDir("model_cli_bad");
  const auto missing =
      test::runCommand(kProcam + " model --points " + (dir / "nope.tiff").string() + " --out " +
                       (dir / "mesh.ply").string());
  EXPECT_EQ(missing.exit_code, 2) << missing.out;
  EXPECT_NE(missing.out.find("nope.tiff"), std::string::npos) << missing.out;
  cv::Mat nan_map(40, 40, CV_32FC3, cv::Scalar::all(std::numeric_limits<float>::quiet_NaN()));
  ASSERT_TRUE(writePointMapTiff(dir / "nan.tiff", nan_map));
  const auto nan_only =
      test::runCommand(kProcam + " model --points " + (dir / "nan.tiff").string() + " --out " +
                       (dir / "mesh.ply").string());
  EXPECT_NE(nan_only.exit_code, 0) << nan_only.out;
  const auto bad_eps = test::runCommand(kProcam + " model --points " + (dir / "nan.tiff").string() +
                                        " --epsilon 3parsecs --out " + (dir / "mesh.ply").string());
  EXPECT_EQ(bad_eps.exit_code, 2) << bad_eps.out;
  EXPECT_FALSE(fs::exists(dir / "mesh.ply"));
}

// The mesh and its report appear together or not at all, each in the format its extension
// names.
TEST(ModelCli, OutputsFollowTheirExtensionsAndAppearTogether) {
  const fs::path dir = freshDir("model_cli_outputs");
  const std::string points = (dir / "points.tiff").string();
  ASSERT_TRUE(writePointMapTiff(points, wallPoints()));
  const auto jpg =
      test::runCommand(kProcam + " model --points " + points + " --out " +
                       (dir / "mesh.ply").string() + " --report " + (dir / "dev.jpg").string());
  EXPECT_EQ(jpg.exit_code, 2) << jpg.out;
  EXPECT_NE(jpg.out.find("--report '" + (dir / "dev.jpg").string() +
                         "': extension '.jpg', expected .png"),
            std::string::npos)
      << jpg.out;
  fs::create_directories(dir / "dev.png" / "in_the_way");  // the report cannot be put in place
  const auto blocked =
      test::runCommand(kProcam + " model --points " + points + " --out " +
                       (dir / "mesh.ply").string() + " --report " + (dir / "dev.png").string());
  EXPECT_EQ(blocked.exit_code, 1) << blocked.out;
  EXPECT_NE(blocked.out.find("no output was changed"), std::string::npos) << blocked.out;
  EXPECT_FALSE(fs::exists(dir / "mesh.ply"));
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 2u);  // points.tiff and the folder: nothing staged left behind
  const auto reg = test::runCommand(kProcam + " register --clouds " + points + " " + points +
                                    " --out " + (dir / "m.obj").string());
  EXPECT_EQ(reg.exit_code, 2) << reg.out;
  EXPECT_NE(reg.out.find("extension '.obj', expected .ply"), std::string::npos) << reg.out;
}

TEST(RegisterCli, MergesTwoOverlappingClouds) {
  const fs::path dir = freshDir("register_cli");
  ASSERT_TRUE(writeCloudPly(dir / "a.ply", cornerCloud({0, 0, 0})));
  ASSERT_TRUE(writeCloudPly(dir / "b.ply", cornerCloud({4, -3, 2})));
  const auto r = test::runCommand(kProcam + " register --clouds " + (dir / "a.ply").string() + " " +
                                  (dir / "b.ply").string() + " --out " + (dir / "m.ply").string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  auto merged = readPly(dir / "m.ply");
  ASSERT_TRUE(merged) << merged.error();
  // Fused, not doubled: the merged model is about one cloud's size.
  EXPECT_LT(merged->cloud.size(), cornerCloud({}).size() * 3 / 2);
}

TEST(RegisterCli, CloudsWithoutOverlapAreRefused) {
  const fs::path dir = freshDir("register_cli_far");
  ASSERT_TRUE(writeCloudPly(dir / "a.ply", cornerCloud({0, 0, 0})));
  ASSERT_TRUE(writeCloudPly(dir / "b.ply", cornerCloud({5000, 5000, 5000})));
  const auto r = test::runCommand(kProcam + " register --clouds " + (dir / "a.ply").string() + " " +
                                  (dir / "b.ply").string() + " --out " + (dir / "m.ply").string());
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_FALSE(fs::exists(dir / "m.ply"));
}

}  // namespace
}  // namespace procam::vision
