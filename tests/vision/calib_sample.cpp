#include "tests/vision/calib_sample.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "tests/support/test_paths.hpp"
#include "vision/decoder.hpp"
#include "vision/map_io.hpp"

namespace procam::vision::test {

namespace {
constexpr int kPoses = kSamplePoses;
const cv::Size kProj = kSampleProjector;
}  // namespace

const Sample* loadSample() {
  static std::optional<Sample> sample;
  static bool tried = false;
  if (tried) return sample ? &*sample : nullptr;
  tried = true;
  const auto shared = procam::test::sharedDir();
  if (!shared) return nullptr;
  Sample s;
  s.root = *shared / "datasets/procam-calibration-sample";
  s.board = *parseBoardSpec("chess:9x7:75");
  auto spec = CodeSpec::make({.proj_width = kProj.width, .proj_height = kProj.height, .step = 2});
  EXPECT_TRUE(spec) << spec.error();
  auto frames = parseLayout("opencv", *spec);
  EXPECT_TRUE(frames) << frames.error();
  if (!spec || !frames) return nullptr;
  std::vector<BoardDetection> det;
  cv::Size size;
  for (int i = 0; i < kPoses; ++i) {
    const std::string name = "capture_" + std::to_string(i);
    auto files = listImages(s.root / name);
    EXPECT_TRUE(files) << files.error();
    auto caps = readCaptures(*files);
    EXPECT_TRUE(caps) << caps.error();
    if (!files || !caps || caps->size() != 42) return nullptr;
    size = (*caps)[40].size();
    det.push_back(detectBoard(s.board, (*caps)[40], name));
    for (bool sub : {false, true}) {
      DecodeOptions opt;
      opt.subpixel = sub;
      auto maps = decode(*spec, *frames, *caps, opt);
      EXPECT_TRUE(maps) << maps.error();
      if (!maps) return nullptr;
      (sub ? s.subpixel : s.integer).push_back({name, maps->col, maps->row});
    }
  }
  auto cam = calibrateCamera(s.board, det, size);
  EXPECT_TRUE(cam) << cam.error();
  if (!cam) return nullptr;
  s.camera = *cam;
  sample = std::move(s);
  return &*sample;
}

double planeRms(const std::vector<cv::Vec3d>& pts, double* dropped_fraction, double* quadric_rms) {
  auto fit = [](const std::vector<cv::Vec3d>& p, cv::Vec3d& c, cv::Vec3d& n) {
    c = {0, 0, 0};
    for (const auto& q : p) c += q;
    c *= 1.0 / double(p.size());
    cv::Mat A(static_cast<int>(p.size()), 3, CV_64F);
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int k = 0; k < 3; ++k) A.at<double>(static_cast<int>(i), k) = p[i][k] - c[k];
    cv::Mat w, u, vt;
    cv::SVD::compute(A, w, u, vt, cv::SVD::NO_UV * 0);
    n = cv::Vec3d(vt.at<double>(2, 0), vt.at<double>(2, 1), vt.at<double>(2, 2));
  };
  cv::Vec3d c, n;
  fit(pts, c, n);
  std::vector<cv::Vec3d> kept;
  for (const auto& q : pts)
    if (std::abs((q - c).dot(n)) < 10) kept.push_back(q);
  *dropped_fraction = 1.0 - double(kept.size()) / double(pts.size());
  fit(kept, c, n);
  double s = 0;
  for (const auto& q : kept) s += std::pow((q - c).dot(n), 2);
  if (quadric_rms) {
    // Diagnostic: the RMS left after a quadric (second-order surface over the plane) instead of
    // the plane. What the quadric absorbs is smooth bending (a calibration that curves the
    // plate), what remains is decoding noise and local errors.
    cv::Vec3d e1 = n.cross(std::abs(n[0]) < 0.9 ? cv::Vec3d(1, 0, 0) : cv::Vec3d(0, 1, 0));
    e1 *= 1.0 / cv::norm(e1);
    const cv::Vec3d e2 = n.cross(e1);
    cv::Mat A(static_cast<int>(kept.size()), 6, CV_64F), b(A.rows, 1, CV_64F);
    for (int i = 0; i < A.rows; ++i) {
      const cv::Vec3d d = kept[static_cast<std::size_t>(i)] - c;
      const double u = d.dot(e1) / 1000, w = d.dot(e2) / 1000;  // metres: a well-scaled system
      const double row[6] = {1, u, w, u * u, u * w, w * w};
      for (int k = 0; k < 6; ++k) A.at<double>(i, k) = row[k];
      b.at<double>(i) = d.dot(n);
    }
    cv::Mat x;
    cv::solve(A, b, x, cv::DECOMP_SVD);
    *quadric_rms = cv::norm(A * x - b) / std::sqrt(double(A.rows));
  }
  return std::sqrt(s / double(kept.size()));
}

}  // namespace procam::vision::test
