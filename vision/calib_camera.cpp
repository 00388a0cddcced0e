#include "vision/calib_camera.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

#include "vision/calib_format.hpp"
#include "vision/opencv_error.hpp"

namespace procam::vision {

std::vector<int> CameraCalibration::usedViews() const {
  std::vector<int> u;
  for (int i = 0; i < static_cast<int>(views.size()); ++i)
    if (views[i].used) u.push_back(i);
  return u;
}

double reprojectionRms(const CameraModel& model, const Pose& pose,
                       const std::vector<cv::Point3f>& object,
                       const std::vector<cv::Point2f>& image) {
  double sum = 0;
  for (std::size_t i = 0; i < object.size(); ++i) {
    const cv::Point2d p =
        model.project(pose.apply(cv::Vec3d(object[i].x, object[i].y, object[i].z)));
    const double dx = p.x - image[i].x, dy = p.y - image[i].y;
    sum += dx * dx + dy * dy;
  }
  return object.empty() ? 0 : std::sqrt(sum / double(object.size()));
}

double maxNormalSpreadDeg(const std::vector<Pose>& poses) {
  double worst = 0;
  for (std::size_t i = 0; i < poses.size(); ++i)
    for (std::size_t j = i + 1; j < poses.size(); ++j) {
      const cv::Vec3d a(poses[i].R(0, 2), poses[i].R(1, 2), poses[i].R(2, 2));
      const cv::Vec3d b(poses[j].R(0, 2), poses[j].R(1, 2), poses[j].R(2, 2));
      // A board seen from either side is the same plane: compare unsigned normals.
      const double c = std::clamp(std::abs(a.dot(b)), 0.0, 1.0);
      worst = std::max(worst, std::acos(c) * 180.0 / CV_PI);
    }
  return worst;
}

namespace {

struct Solve {
  CameraModel model;
  double rms = 0;
  std::vector<Pose> poses;
};

std::expected<Solve, std::string> solve(const std::vector<cv::Point3f>& object,
                                        const std::vector<std::vector<cv::Point2f>>& image,
                                        cv::Size size, int flags) {
  std::vector<std::vector<cv::Point3f>> obj(image.size(), object);
  cv::Mat K, D;
  std::vector<cv::Mat> rvecs, tvecs;
  Solve s;
  try {
    s.rms = cv::calibrateCamera(obj, image, size, K, D, rvecs, tvecs, flags,
                                {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12});
  } catch (const cv::Exception& e) {
    return std::unexpected("camera calibration: " + openCvRefusal(e));
  }
  s.model.K = cv::Matx33d(K.ptr<double>());
  s.model.size = size;
  if (auto r = s.model.setDistortion(D); !r) return std::unexpected(r.error());
  if (auto r = s.model.validate("calibrated camera"); !r) return std::unexpected(r.error());
  for (std::size_t i = 0; i < rvecs.size(); ++i)
    s.poses.push_back(
        Pose::fromRodrigues(cv::Vec3d(rvecs[i].ptr<double>()), cv::Vec3d(tvecs[i].ptr<double>())));
  return s;
}

}  // namespace

std::expected<CameraCalibration, std::string> calibrateCamera(
    const BoardSpec& board, const std::vector<BoardDetection>& detections, cv::Size image_size,
    const CameraCalibrationOptions& opt) {
  CameraCalibration out;
  std::string missing;
  for (const auto& d : detections) {
    CalibrationView v;
    v.name = d.view;
    v.corners = d.corners;
    if (!d.found()) {
      v.reason = d.failure.empty() ? "board not found" : d.failure;
      missing += "\n  " + v.name + ": " + v.reason;
    } else if (d.corners.size() != static_cast<std::size_t>(board.inner.area())) {
      v.reason = detail::format("{} corners, expected {}", d.corners.size(), board.inner.area());
      missing += "\n  " + v.name + ": " + v.reason;
    } else {
      v.used = true;
    }
    out.views.push_back(std::move(v));
  }
  if (image_size.width < 1 || image_size.height < 1)
    return std::unexpected("camera calibration: image size is unknown");
  const auto object = board.objectPoints();
  for (;;) {
    const std::vector<int> used = out.usedViews();
    if (static_cast<int>(used.size()) < opt.min_views)
      return std::unexpected(detail::format(
          "camera calibration: {} usable view(s) of {}, at least {} needed; left out:{}",
          used.size(), out.views.size(), opt.min_views, missing.empty() ? " none" : missing));
    std::vector<std::vector<cv::Point2f>> image;
    for (int i : used) image.push_back(out.views[i].corners);
    auto s = solve(object, image, image_size, opt.flags);
    if (!s) return std::unexpected("camera calibration: " + s.error());
    const double spread = maxNormalSpreadDeg(s->poses);
    if (spread < opt.min_tilt_spread_deg)
      return std::unexpected(detail::format(
          "camera calibration: degenerate poses: the {} boards are all parallel (normals within "
          "{:.2f} deg, at least {} deg needed); tilt the board differently between views",
          used.size(), spread, opt.min_tilt_spread_deg));
    std::vector<double> rms;
    for (std::size_t k = 0; k < used.size(); ++k) {
      auto& v = out.views[used[k]];
      v.board_to_device = s->poses[k];
      v.rms_px = reprojectionRms(s->model, s->poses[k], object, v.corners);
      rms.push_back(v.rms_px);
    }
    std::vector<double> sorted = rms;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit =
        std::max(opt.outlier_factor * sorted[sorted.size() / 2], opt.outlier_floor_px);
    int worst = -1;
    for (std::size_t k = 0; k < used.size(); ++k)
      if (rms[k] > limit && (worst < 0 || rms[k] > rms[static_cast<std::size_t>(worst)]))
        worst = static_cast<int>(k);
    if (worst >= 0 && static_cast<int>(used.size()) > opt.min_views) {
      auto& v = out.views[used[static_cast<std::size_t>(worst)]];
      v.used = false;
      v.reason =
          detail::format("outlier: reprojection RMS {:.3f} px > limit {:.3f} px", v.rms_px, limit);
      missing += "\n  " + v.name + ": " + v.reason;
      continue;  // one at a time: the worst view can drag the others' residuals up
    }
    out.model = s->model;
    out.rms_px = s->rms;
    return out;
  }
}

}  // namespace procam::vision
