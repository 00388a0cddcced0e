#include "firmware_host/surface_model/autocalibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "vision/device_pose.hpp"
#include "vision/finite_point.hpp"
#include "vision/opencv_error.hpp"

namespace procam::unit {
namespace {

struct Correspondences {
  std::vector<cv::Point3d> world;
  std::vector<cv::Point2d> image;
};

double reprojection(const vision::CameraModel& model, const vision::Pose& pose,
                    const cv::Point3d& X, const cv::Point2d& x) {
  const cv::Point2d p = model.project(pose.apply(cv::Vec3d(X.x, X.y, X.z)));
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) return std::numeric_limits<double>::infinity();
  return std::hypot(p.x - x.x, p.y - x.y);
}

std::expected<PoseRecovery, std::string> solve(const std::string& what, const Correspondences& c,
                                               const vision::CameraModel& model,
                                               const vision::Pose& old_pose,
                                               const AutocalibrationOptions& o) {
  if (c.world.size() < o.min_inliers)
    return std::unexpected(what + ": " + std::to_string(c.world.size()) +
                           " correspondences, at least " + std::to_string(o.min_inliers) +
                           " needed (does the model cover what the device sees?)");
  const cv::Mat K(model.K);
  const cv::Mat dist = model.distortionMat();
  cv::Vec3d rvec = old_pose.rodrigues(), tvec = old_pose.T;
  cv::Mat inliers;
  try {
    // The old pose seeds the search; a moved device is still near it.
    if (!cv::solvePnPRansac(c.world, c.image, K, dist, rvec, tvec, true, 300,
                            static_cast<float>(o.ransac_px), 0.999, inliers, cv::SOLVEPNP_EPNP))
      return std::unexpected(what + ": no consistent pose (RANSAC found no inlier set)");
  } catch (const cv::Exception& e) {
    return std::unexpected(what + ": " + vision::openCvRefusal(e));
  }
  std::vector<std::size_t> chosen;
  for (int k = 0; k < inliers.rows; ++k)
    chosen.push_back(static_cast<std::size_t>(inliers.at<int>(k)));
  vision::Pose pose = vision::Pose::fromRodrigues(rvec, tvec);
  double rms = 0;
  for (int pass = 0; pass < 2; ++pass) {
    if (chosen.size() < o.min_inliers)
      return std::unexpected(what + ": " + std::to_string(chosen.size()) + " inliers of " +
                             std::to_string(c.world.size()) + ", at least " +
                             std::to_string(o.min_inliers) + " needed");
    std::vector<cv::Point3d> w;
    std::vector<cv::Point2d> x;
    for (std::size_t k : chosen) w.push_back(c.world[k]), x.push_back(c.image[k]);
    try {
      cv::Mat rv(pose.rodrigues()), tv(pose.T);
      cv::solvePnPRefineLM(w, x, K, dist, rv, tv);
      pose = vision::Pose::fromRodrigues(cv::Vec3d(rv.ptr<double>()), cv::Vec3d(tv.ptr<double>()));
    } catch (const cv::Exception& e) {
      return std::unexpected(what + ": refinement failed: " + vision::openCvRefusal(e));
    }
    double sum2 = 0;
    for (std::size_t k : chosen) {
      const double r = reprojection(model, pose, c.world[k], c.image[k]);
      sum2 += r * r;
    }
    rms = std::sqrt(sum2 / static_cast<double>(chosen.size()));
    if (pass == 1) break;
    const double gate = std::max(o.min_inlier_px, 3.0 * rms);
    chosen.clear();
    for (std::size_t k = 0; k < c.world.size(); ++k)
      if (reprojection(model, pose, c.world[k], c.image[k]) <= gate) chosen.push_back(k);
  }
  const double fraction = static_cast<double>(chosen.size()) / static_cast<double>(c.world.size());
  if (fraction < o.min_inlier_fraction)
    return std::unexpected(what + ": " + std::to_string(chosen.size()) + " of " +
                           std::to_string(c.world.size()) +
                           " correspondences agree with the "
                           "pose, expected at least " +
                           std::to_string(o.min_inlier_fraction) +
                           " of them (codes of two poses: moved during the set?)");
  if (!(rms <= o.max_rms_px))
    return std::unexpected(what + ": reprojection RMS " + std::to_string(rms) +
                           " px over the inliers, expected at most " +
                           std::to_string(o.max_rms_px) +
                           " px (codes of two poses: moved during the set?)");
  PoseRecovery r;
  r.world_to_device = pose;
  r.correspondences = c.world.size();
  r.inliers = chosen.size();
  r.rms_px = rms;
  std::vector<double> all;
  all.reserve(c.world.size());
  for (std::size_t k = 0; k < c.world.size(); ++k)
    all.push_back(reprojection(model, pose, c.world[k], c.image[k]));
  std::nth_element(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(all.size() / 2),
                   all.end());
  r.median_px = all[all.size() / 2];
  r.rotation_change_deg = vision::rotationDifferenceDeg(old_pose.R, pose.R);
  r.centre_change_mm = cv::norm(old_pose.centreOfTarget() - pose.centreOfTarget());
  return r;
}

}  // namespace

std::expected<PoseRecovery, std::string> recoverProjectorPose(const SurfaceModel& model,
                                                              int projector,
                                                              std::span<const CodeMaps> maps,
                                                              const AutocalibrationOptions& o) {
  const UnitCalibration& cal = model.calibration();
  if (projector < 0 || projector >= static_cast<int>(cal.projectors.size()))
    return std::unexpected("autocalibration: projector " + std::to_string(projector) +
                           ", expected 0.." + std::to_string(cal.projectors.size() - 1));
  const auto& dev = cal.projectors[static_cast<std::size_t>(projector)];
  const std::string what = "autocalibration of projector " + dev.name;
  if (o.pixel_step < 1) return std::unexpected(what + ": pixel_step must be at least 1");
  Correspondences c;
  for (const CodeMaps& m : maps) {
    if (m.projector != projector)
      return std::unexpected(what + ": maps of projector " + std::to_string(m.projector) +
                             " given, expected only projector " + std::to_string(projector));
    if (m.camera < 0 || m.camera >= static_cast<int>(cal.cameras.size()))
      return std::unexpected(what + ": maps of camera " + std::to_string(m.camera) +
                             " which the calibration does not have");
    const cv::Mat& world = model.worldPoints(m.camera);
    if (world.empty()) continue;  // the model has nothing from this camera
    if (m.col.type() != CV_32FC1 || m.row.type() != CV_32FC1 || m.col.size() != world.size() ||
        m.row.size() != world.size())
      return std::unexpected(what + ": camera " + std::to_string(m.camera) +
                             " maps must be CV_32F col and row of the camera size (both axes "
                             "are needed for a pose)");
    for (int y = 0; y < world.rows; y += o.pixel_step)
      for (int x = 0; x < world.cols; x += o.pixel_step) {
        const cv::Vec3f X = world.at<cv::Vec3f>(y, x);
        const float u = m.col.at<float>(y, x), v = m.row.at<float>(y, x);
        if (!vision::isFinitePoint(X) || !std::isfinite(u) || !std::isfinite(v)) continue;
        c.world.emplace_back(X[0], X[1], X[2]);
        c.image.emplace_back(u, v);
      }
  }
  return solve(what, c, dev.model, dev.world_to_device, o);
}

std::expected<std::vector<CodeMaps>, std::string> codesAgreeingWithPose(
    const SurfaceModel& model, int projector, std::span<const CodeMaps> maps,
    const vision::Pose& world_to_device, double gate_px, std::vector<std::size_t>* dropped) {
  const UnitCalibration& cal = model.calibration();
  if (projector < 0 || projector >= static_cast<int>(cal.projectors.size()))
    return std::unexpected("autocalibration: projector " + std::to_string(projector) +
                           ", expected 0.." + std::to_string(cal.projectors.size() - 1));
  const auto& dev = cal.projectors[static_cast<std::size_t>(projector)];
  const std::string what = "codes of projector " + dev.name + " against its recovered pose";
  if (!(gate_px > 0))
    return std::unexpected(what + ": gate_px " + std::to_string(gate_px) + ", expected > 0");
  std::vector<CodeMaps> out;
  if (dropped) dropped->assign(maps.size(), 0);
  for (std::size_t k = 0; k < maps.size(); ++k) {
    const CodeMaps& m = maps[k];
    if (m.projector != projector)
      return std::unexpected(what + ": maps of projector " + std::to_string(m.projector) +
                             " given, expected only projector " + std::to_string(projector));
    CodeMaps kept{m.camera, m.projector, m.col.clone(), m.row.clone()};
    const cv::Mat& world = m.camera >= 0 && m.camera < static_cast<int>(cal.cameras.size())
                               ? model.worldPoints(m.camera)
                               : cv::Mat();
    if (!world.empty() && kept.col.type() == CV_32FC1 && kept.row.type() == CV_32FC1 &&
        kept.col.size() == world.size() && kept.row.size() == world.size()) {
      for (int y = 0; y < world.rows; ++y)
        for (int x = 0; x < world.cols; ++x) {
          const cv::Vec3f X = world.at<cv::Vec3f>(y, x);
          float& u = kept.col.at<float>(y, x);
          float& v = kept.row.at<float>(y, x);
          if (!vision::isFinitePoint(X) || !std::isfinite(u) || !std::isfinite(v)) continue;
          if (reprojection(dev.model, world_to_device, {X[0], X[1], X[2]}, {u, v}) <= gate_px)
            continue;
          u = v = std::numeric_limits<float>::quiet_NaN();
          if (dropped) ++(*dropped)[k];
        }
    }
    out.push_back(std::move(kept));
  }
  return out;
}

std::expected<PoseRecovery, std::string> recoverCameraPose(const SurfaceModel& model, int camera,
                                                           std::span<const CodeMaps> maps,
                                                           const AutocalibrationOptions& o) {
  const UnitCalibration& cal = model.calibration();
  if (camera < 0 || camera >= static_cast<int>(cal.cameras.size()))
    return std::unexpected("autocalibration: camera " + std::to_string(camera) + ", expected 0.." +
                           std::to_string(cal.cameras.size() - 1));
  const auto& dev = cal.cameras[static_cast<std::size_t>(camera)];
  const std::string what = "autocalibration of camera " + dev.name;
  Correspondences c;
  for (const CodeMaps& m : maps) {
    if (m.camera != camera)
      return std::unexpected(what + ": maps of camera " + std::to_string(m.camera) +
                             " given, expected only camera " + std::to_string(camera));
    // The model's knowledge of this projector's codes: the moved camera's own old codes first
    // (they cover what it sees), then every other camera's.
    std::vector<int> sources{camera};
    for (int k = 0; k < static_cast<int>(cal.cameras.size()); ++k)
      if (k != camera) sources.push_back(k);
    for (int s : sources) {
      const CodeMaps* ref = model.maps(s, m.projector);
      const cv::Mat& world = model.worldPoints(s);
      // A pair awaiting its codes holds those of its projector's old pose: no reference.
      if (!ref || ref->row.empty() || world.empty() || model.awaitingCodes(s, m.projector))
        continue;
      auto matches = vision::matchByCodes(ref->col, ref->row, world, m.col, m.row, o.cell_px);
      if (!matches) return std::unexpected(what + ": " + matches.error());
      for (const auto& mc : *matches) {
        c.world.emplace_back(mc.point_a[0], mc.point_a[1], mc.point_a[2]);
        c.image.push_back(mc.pixel_b);
      }
      break;  // one source per projector: the same cells twice would weigh them double
    }
  }
  return solve(what, c, dev.model, dev.world_to_device, o);
}

}  // namespace procam::unit
