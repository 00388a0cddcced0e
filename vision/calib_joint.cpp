#include "vision/calib_joint.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <memory>

#include "vision/camera_model_autodiff.hpp"

namespace procam::vision {

namespace {

namespace ad = autodiff;

// A chessboard corner seen by the camera: (camera intrinsics, board -> camera).
struct BoardCornerResidual {
  cv::Point3f model;
  cv::Point2f seen;
  double weight;
  template <typename T>
  bool operator()(const T* cam, const T* board_to_camera, T* r) const {
    const double X[3] = {model.x, model.y, model.z};
    T Xc[3], q[2];
    ad::transform(board_to_camera, X, Xc);
    if (!ad::project(cam, nullptr, Xc, q)) return false;
    r[0] = weight * (q[0] - double(seen.x));
    r[1] = weight * (q[1] - double(seen.y));
    return true;
  }
};

// A dense point: the camera pixel's ray meets the board plane and the point is projected into
// the projector: (camera intrinsics, projector intrinsics, camera -> projector, board -> camera).
struct BoardDenseResidual {
  cv::Point2d camera_px;
  cv::Point2f projector_px;
  double weight;
  const CameraModel* camera;  // the rest of the lens model (rational terms: none here)
  template <typename T>
  bool operator()(const T* cam, const T* proj, const T* cam_to_proj, const T* board_to_camera,
                  T* r) const {
    T dir[3], X[3], Xp[3], q[2];
    if (!ad::ray(cam, nullptr, *camera, camera_px, dir)) return false;
    const T origin[3] = {T(0), T(0), T(0)};
    if (!ad::hitBoard(board_to_camera, origin, dir, X)) return false;
    ad::transform(cam_to_proj, X, Xp);
    if (!ad::project(proj, nullptr, Xp, q)) return false;
    r[0] = weight * (q[0] - double(projector_px.x));
    r[1] = weight * (q[1] - double(projector_px.y));
    return true;
  }
};

// Five distortion coefficients, no rational terms: the joint model is OpenCV's default one.
CameraModel fiveTermModel(const CameraModel& m) {
  CameraModel out = m;
  for (int i = 5; i < kMaxDistortion; ++i) out.dist[i] = 0;
  out.dist_count = 5;
  return out;
}

}  // namespace

std::expected<JointSolution, std::string> refineJointly(const JointProblem& jp,
                                                        int max_iterations) {
  const std::size_t V = jp.corners.size();
  if (V == 0 || jp.dense.size() != V || jp.board_to_camera.size() != V)
    return std::unexpected("joint refinement: views, poses and dense points do not line up");
  const CameraModel cam_base = fiveTermModel(jp.camera), proj_base = fiveTermModel(jp.projector);
  ad::Intrinsics cam = ad::packIntrinsics(cam_base), proj = ad::packIntrinsics(proj_base);
  ad::PoseParams c2p = ad::packPose(jp.cam_to_proj);
  std::vector<ad::PoseParams> b2c;
  for (const auto& p : jp.board_to_camera) b2c.push_back(ad::packPose(p));

  ceres::Problem problem;
  for (std::size_t v = 0; v < V; ++v) {
    for (std::size_t i = 0; i < jp.corners[v].size(); ++i) {
      auto* f =
          new ceres::AutoDiffCostFunction<BoardCornerResidual, 2, ad::kIntrinsics, ad::kPoseParams>(
              new BoardCornerResidual{jp.corner_model[i], jp.corners[v][i], jp.camera_weight});
      problem.AddResidualBlock(f, nullptr, cam.data(), b2c[v].data());
    }
    const auto& d = jp.dense[v];
    for (std::size_t i = 0; i < d.camera_px.size(); ++i) {
      auto* f =
          new ceres::AutoDiffCostFunction<BoardDenseResidual, 2, ad::kIntrinsics, ad::kIntrinsics,
                                          ad::kPoseParams, ad::kPoseParams>(new BoardDenseResidual{
              d.camera_px[i], d.projector_px[i], jp.projector_weight, &cam_base});
      problem.AddResidualBlock(f, nullptr, cam.data(), proj.data(), c2p.data(), b2c[v].data());
    }
  }

  ceres::Solver::Options options;
  // The board poses are eliminated first (Ceres finds them: no two share a residual), in the
  // order they were added, so the result is the same to the last bit every run.
  options.linear_solver_type = ceres::DENSE_SCHUR;
  options.max_num_iterations = max_iterations;
  options.function_tolerance = 1e-7;  // the cost no longer moves
  // The separate fits are a close start: begin near Gauss-Newton (see calib_rig_bundle.cpp).
  options.initial_trust_region_radius = 1e6;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (summary.termination_type == ceres::FAILURE || !summary.IsSolutionUsable())
    return std::unexpected("joint refinement: " + summary.message);

  JointSolution out;
  out.refined = jp;
  out.refined.camera = ad::unpackIntrinsics(cam_base, cam.data());
  out.refined.projector = ad::unpackIntrinsics(proj_base, proj.data());
  out.refined.cam_to_proj = ad::unpackPose(c2p.data());
  for (std::size_t v = 0; v < V; ++v)
    out.refined.board_to_camera[v] = ad::unpackPose(b2c[v].data());
  out.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  if (auto r = out.refined.camera.validate("jointly refined camera"); !r)
    return std::unexpected(r.error());
  if (auto r = out.refined.projector.validate("jointly refined projector"); !r)
    return std::unexpected(r.error());

  // Unweighted RMS per view and overall, at the solution.
  double sc = 0, sp = 0;
  std::size_t nc = 0, np = 0;
  for (std::size_t v = 0; v < V; ++v) {
    double a = 0, b = 0, r[2];
    for (std::size_t i = 0; i < jp.corners[v].size(); ++i) {
      const BoardCornerResidual f{jp.corner_model[i], jp.corners[v][i], 1.0};
      if (f(cam.data(), b2c[v].data(), r)) a += r[0] * r[0] + r[1] * r[1];
    }
    const auto& d = jp.dense[v];
    for (std::size_t i = 0; i < d.camera_px.size(); ++i) {
      const BoardDenseResidual f{d.camera_px[i], d.projector_px[i], 1.0, &cam_base};
      if (f(cam.data(), proj.data(), c2p.data(), b2c[v].data(), r)) b += r[0] * r[0] + r[1] * r[1];
    }
    const std::size_t ncv = jp.corners[v].size(), npv = d.camera_px.size();
    out.camera_rms_px.push_back(ncv ? std::sqrt(a / double(ncv)) : 0);
    out.projector_rms_px.push_back(npv ? std::sqrt(b / double(npv)) : 0);
    sc += a;
    sp += b;
    nc += ncv;
    np += npv;
  }
  out.camera_rms_px_all = nc ? std::sqrt(sc / double(nc)) : 0;
  out.projector_rms_px_all = np ? std::sqrt(sp / double(np)) : 0;
  out.rms_px_all = (nc + np) ? std::sqrt((sc + sp) / double(nc + np)) : 0;
  return out;
}

}  // namespace procam::vision
