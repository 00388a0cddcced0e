#include "vision/calib_projector.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>

#include "vision/calib_format.hpp"
#include "vision/calib_joint.hpp"
#include "vision/opencv_error.hpp"

namespace procam::vision {

DenseCorrespondences denseCorrespondences(const CameraModel& camera, const Pose& b2c,
                                          const BoardSpec& board, const DecodedView& view,
                                          const ProjectorCalibrationOptions& opt) {
  DenseCorrespondences d;
  const auto outline = board.outline(opt.board_margin_squares);
  const double x0 = outline[0].x, y0 = outline[0].y, x1 = outline[2].x, y1 = outline[2].y;
  const cv::Vec3d n(b2c.R(0, 2), b2c.R(1, 2), b2c.R(2, 2));
  const double nd = n.dot(b2c.T);
  const cv::Matx33d Rt = b2c.R.t();
  const int stride = std::max(1, opt.sample_stride);
  // Start half a stride in so the samples sit evenly inside the image.
  for (int y = stride / 2; y < view.col.rows; y += stride) {
    const float* cr = view.col.ptr<float>(y);
    const float* rr = view.row.ptr<float>(y);
    for (int x = stride / 2; x < view.col.cols; x += stride) {
      if (!std::isfinite(cr[x]) || !std::isfinite(rr[x])) continue;
      const cv::Vec3d r = camera.ray({double(x), double(y)});
      const double den = n.dot(r);
      if (!std::isfinite(den) || std::abs(den) < 1e-9) continue;
      const double t = nd / den;
      if (!(t > 0)) continue;
      const cv::Vec3d b = Rt * (t * r - b2c.T);
      if (b[0] < x0 || b[0] > x1 || b[1] < y0 || b[1] > y1) continue;
      d.camera_px.emplace_back(float(x), float(y));
      d.projector_px.emplace_back(cr[x], rr[x]);
      d.board.emplace_back(float(b[0]), float(b[1]), 0.f);
    }
  }
  return d;
}

namespace {

struct ProjectorFit {
  CameraModel model;
  double rms = 0;
  std::vector<Pose> board_to_proj;
};

std::expected<ProjectorFit, std::string> fitProjector(
    const std::vector<std::vector<cv::Point3f>>& obj,
    const std::vector<std::vector<cv::Point2f>>& img, cv::Size size) {
  cv::Mat K, D;
  std::vector<cv::Mat> rv, tv;
  ProjectorFit f;
  try {
    f.rms = cv::calibrateCamera(obj, img, size, K, D, rv, tv, 0,
                                {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-10});
  } catch (const cv::Exception& e) {
    return std::unexpected(std::string("projector calibration: cv::calibrateCamera failed: ") +
                           openCvRefusal(e));
  }
  f.model.K = cv::Matx33d(K.ptr<double>());
  f.model.size = size;
  if (auto r = f.model.setDistortion(D); !r) return std::unexpected(r.error());
  if (auto r = f.model.validate("projector"); !r)
    return std::unexpected("projector calibration: " + r.error());
  for (std::size_t i = 0; i < rv.size(); ++i)
    f.board_to_proj.push_back(
        Pose::fromRodrigues(cv::Vec3d(rv[i].ptr<double>()), cv::Vec3d(tv[i].ptr<double>())));
  return f;
}

// Rotation mean by projecting the summed matrices back onto SO(3) (the chordal L2 mean).
Pose averagePose(const std::vector<Pose>& poses) {
  cv::Matx33d S = cv::Matx33d::zeros();
  cv::Vec3d T(0, 0, 0);
  for (const auto& p : poses) {
    S += p.R;
    T += p.T;
  }
  cv::Mat w, u, vt;
  cv::SVD::compute(cv::Mat(S), w, u, vt);
  cv::Mat R = u * vt;
  if (cv::determinant(R) < 0) {
    u.col(2) *= -1;
    R = u * vt;
  }
  Pose out;
  out.R = cv::Matx33d(R.ptr<double>());
  out.T = T * (1.0 / double(poses.size()));
  return out;
}

}  // namespace

std::expected<ProCamCalibration, std::string> calibrateProCam(
    const BoardSpec& board, const CameraCalibration& camera,
    const std::vector<DecodedView>& decoded, cv::Size proj_size,
    const ProjectorCalibrationOptions& opt) {
  if (decoded.size() != camera.views.size())
    return std::unexpected(
        detail::format("projector calibration: {} decoded views for {} camera views",
                       decoded.size(), camera.views.size()));
  if (proj_size.width < 2 || proj_size.height < 2)
    return std::unexpected("projector calibration: projector size is unknown (give --proj WxH)");
  const cv::Size cam_size = camera.model.size;
  std::vector<std::size_t> views;
  std::vector<DenseCorrespondences> dense;
  std::string left_out;
  std::vector<ProCamViewReport> reports;
  for (std::size_t v = 0; v < decoded.size(); ++v) {
    const auto& dv = decoded[v];
    if (!camera.views[v].used) continue;
    if (dv.col.type() != CV_32F || dv.row.type() != CV_32F || dv.col.size() != cam_size ||
        dv.row.size() != cam_size)
      return std::unexpected(detail::format(
          "projector calibration: view {}: decoded maps must be CV_32F {}x{} like the camera "
          "images, got {}x{} and {}x{}",
          dv.name, cam_size.width, cam_size.height, dv.col.cols, dv.col.rows, dv.row.cols,
          dv.row.rows));
    auto d = denseCorrespondences(camera.model, camera.views[v].board_to_device, board, dv, opt);
    if (static_cast<int>(d.camera_px.size()) < opt.min_points_per_view) {
      left_out += detail::format("\n  {}: {} decoded points on the board, {} needed", dv.name,
                                 d.camera_px.size(), opt.min_points_per_view);
      continue;
    }
    views.push_back(v);
    dense.push_back(std::move(d));
  }
  if (views.size() < 3)
    return std::unexpected(
        detail::format("projector calibration: {} usable view(s), at least 3 needed; left out:{}",
                       views.size(), left_out.empty() ? " none" : left_out));

  // First fit, then drop wrong decodes and fit again.
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (auto& d : dense) {
    obj.push_back(d.board);
    img.push_back(d.projector_px);
  }
  auto fit = fitProjector(obj, img, proj_size);
  if (!fit) return std::unexpected(fit.error());
  for (std::size_t k = 0; k < dense.size(); ++k) {
    auto& d = dense[k];
    std::vector<double> e(d.board.size());
    for (std::size_t i = 0; i < d.board.size(); ++i) {
      const cv::Point2d q = fit->model.project(
          fit->board_to_proj[k].apply({d.board[i].x, d.board[i].y, d.board[i].z}));
      e[i] = std::hypot(q.x - d.projector_px[i].x, q.y - d.projector_px[i].y);
    }
    std::vector<double> s = e;
    std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
    const double limit = std::max(opt.outlier_px, opt.outlier_factor * s[s.size() / 2]);
    DenseCorrespondences kept;
    for (std::size_t i = 0; i < e.size(); ++i)
      if (e[i] <= limit) {
        kept.camera_px.push_back(d.camera_px[i]);
        kept.projector_px.push_back(d.projector_px[i]);
        kept.board.push_back(d.board[i]);
      }
    d = std::move(kept);
    obj[k] = d.board;
    img[k] = d.projector_px;
  }
  fit = fitProjector(obj, img, proj_size);
  if (!fit) return std::unexpected(fit.error());

  std::vector<Pose> c2p;
  for (std::size_t k = 0; k < views.size(); ++k)
    c2p.push_back(camera.views[views[k]].board_to_device.inverse().then(fit->board_to_proj[k]));

  ProCamCalibration out;
  out.rig.camera = camera.model;
  out.rig.projector = fit->model;
  out.rig.cam_to_proj = averagePose(c2p);
  out.rig.camera_rms_px = camera.rms_px;
  out.rig.projector_rms_px = fit->rms;
  const auto model = board.objectPoints();
  for (std::size_t k = 0; k < views.size(); ++k) {
    ProCamViewReport r;
    r.name = decoded[views[k]].name;
    r.dense_points = dense[k].camera_px.size();
    r.camera_rms_px = camera.views[views[k]].rms_px;
    r.projector_rms_px = reprojectionRms(fit->model, fit->board_to_proj[k], obj[k], img[k]);
    r.joint_camera_rms_px = r.camera_rms_px;
    r.joint_projector_rms_px = r.projector_rms_px;
    out.views.push_back(r);
  }
  out.joint_camera_rms_px = camera.rms_px;
  out.joint_projector_rms_px = fit->rms;
  out.rig.joint_rms_px = std::numeric_limits<double>::quiet_NaN();
  if (!opt.joint_refinement) return out;

  JointProblem jp;
  jp.camera = camera.model;
  jp.projector = fit->model;
  jp.cam_to_proj = out.rig.cam_to_proj;
  jp.corner_model = model;
  std::size_t nc = 0, np = 0;
  for (std::size_t k = 0; k < views.size(); ++k) {
    jp.board_to_camera.push_back(camera.views[views[k]].board_to_device);
    jp.corners.push_back(camera.views[views[k]].corners);
    jp.dense.push_back(dense[k]);
    nc += camera.views[views[k]].corners.size();
    np += dense[k].camera_px.size();
  }
  // The two groups count equally in total, however many dense points there are: otherwise the
  // dense points would swamp the corners that pin the camera down.
  jp.camera_weight = 1;
  jp.projector_weight = std::sqrt(double(nc) / double(np));
  auto sol = refineJointly(jp, opt.max_iterations);
  if (!sol) return std::unexpected("projector calibration: " + sol.error());
  out.rig.camera = sol->refined.camera;
  out.rig.projector = sol->refined.projector;
  out.rig.cam_to_proj = sol->refined.cam_to_proj;
  out.rig.joint_rms_px = sol->rms_px_all;
  out.joint_camera_rms_px = sol->camera_rms_px_all;
  out.joint_projector_rms_px = sol->projector_rms_px_all;
  out.joint_iterations = sol->iterations;
  for (std::size_t k = 0; k < views.size(); ++k) {
    out.views[k].joint_camera_rms_px = sol->camera_rms_px[k];
    out.views[k].joint_projector_rms_px = sol->projector_rms_px[k];
  }
  return out;
}

}  // namespace procam::vision
