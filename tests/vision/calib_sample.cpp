#include "tests/vision/calib_sample.hpp"

#include <cmath>
#include <optional>
#include <utility>

#include "tests/support/test_paths.hpp"
#include "vision/decoder.hpp"
#include "vision/map_io.hpp"

namespace procam::vision::test {

namespace {
constexpr int kPoses = kSamplePoses;
const cv::Size kProj = kSampleProjector;
constexpr std::size_t kFramesPerPose = 42;  // 10 + 10 bits with complements, white, black
}  // namespace

std::expected<Sample, std::string> readSample(const std::filesystem::path& root) {
  Sample s;
  s.root = root;
  s.board = *parseBoardSpec("chess:9x7:75");
  auto spec = CodeSpec::make({.proj_width = kProj.width, .proj_height = kProj.height, .step = 2});
  if (!spec) return std::unexpected(spec.error());
  auto frames = parseLayout("opencv", *spec);
  if (!frames) return std::unexpected(frames.error());
  std::vector<BoardDetection> det;
  cv::Size size;
  for (int i = 0; i < kPoses; ++i) {
    const std::string name = "capture_" + std::to_string(i);
    auto files = listImages(root / name);
    if (!files) return std::unexpected(files.error());
    if (files->size() != kFramesPerPose)
      return std::unexpected((root / name).string() + ": " + std::to_string(files->size()) +
                             " images, expected " + std::to_string(kFramesPerPose));
    auto caps = readCaptures(*files);
    if (!caps) return std::unexpected(caps.error());
    size = (*caps)[40].size();
    det.push_back(detectBoard(s.board, (*caps)[40], name));
    // Every pose's board is found in the sample as shipped; a view left out would silently drop
    // its plate from the tests.
    if (!det.back().found())
      return std::unexpected((root / name).string() + ": no board (" + det.back().failure + ")");
    for (bool sub : {false, true}) {
      DecodeOptions opt;
      opt.subpixel = sub;
      auto maps = decode(*spec, *frames, *caps, opt);
      if (!maps) return std::unexpected((root / name).string() + ": " + maps.error());
      (sub ? s.subpixel : s.integer).push_back({name, maps->col, maps->row});
    }
  }
  auto cam = calibrateCamera(s.board, det, size);
  if (!cam) return std::unexpected(root.string() + ": camera calibration: " + cam.error());
  s.camera = *cam;
  return s;
}

std::expected<std::optional<Sample>, std::string> readSharedSample(
    const std::optional<std::filesystem::path>& shared) {
  if (!shared) return std::nullopt;
  const auto root = *shared / "datasets" / kSampleFolder;
  std::error_code ec;
  if (!std::filesystem::exists(root, ec)) return std::nullopt;
  auto s = readSample(root);
  if (!s) return std::unexpected("the shared sample is damaged or incomplete: " + s.error());
  return std::optional<Sample>(std::move(*s));
}

std::expected<const Sample*, std::string> loadSample() {
  // Every test that asks after a failure gets the same failure.
  static const auto loaded = readSharedSample(procam::test::sharedDir());
  if (!loaded) return std::unexpected(loaded.error());
  return *loaded ? &**loaded : nullptr;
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
