#pragma once
// The unit bundle's residuals (calib_rig_bundle.cpp), in their own header so that a test can
// hold the hand-chained Jacobian of the code residual against automatic differentiation of the
// same formula.
#include <ceres/ceres.h>

#include <array>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/camera_model.hpp"
#include "vision/camera_model_autodiff.hpp"

namespace procam::vision::bundle_residuals {

namespace ad = autodiff;

// A rational model's k4..k6, held during the refinement; null when the model has none.
struct Rational {
  std::array<double, 3> k{};
  bool any = false;
  explicit Rational(const CameraModel& m) {
    for (int i = 0; i < 3; ++i) any = (k[i] = m.dist[5 + i]) != 0 || any;
  }
  const double* get() const { return any ? k.data() : nullptr; }
};

// A chessboard corner in a camera: (board -> world, world -> camera, camera intrinsics).
struct CornerResidual {
  cv::Point3f model;
  cv::Point2f seen;
  double weight;
  const double* rational;
  template <typename T>
  bool operator()(const T* board, const T* cam_pose, const T* cam, T* r) const {
    const double X[3] = {model.x, model.y, model.z};
    T Xw[3], Xc[3], q[2];
    ad::transform(board, X, Xw);
    ad::transform(cam_pose, Xw, Xc);
    if (!ad::project(cam, rational, Xc, q)) return false;
    r[0] = weight * (q[0] - double(seen.x));
    r[1] = weight * (q[1] - double(seen.y));
    return true;
  }
};

// A code sample: the camera pixel's ray meets the board plane (in the world frame) and the point
// is projected into the projector: (board, camera pose, camera intrinsics, projector pose,
// projector intrinsics).
struct CodeResidual {
  cv::Point2d camera_px;
  cv::Point2f projector_px;
  double weight;
  const CameraModel* camera;  // the rest of the camera's lens model
  const double *cam_rational, *proj_rational;
  template <typename T>
  bool operator()(const T* board, const T* cam_pose, const T* cam, const T* proj_pose,
                  const T* proj, T* r) const {
    T dir_c[3], dir_w[3], centre[3], Xw[3], Xp[3], q[2];
    if (!ad::ray(cam, cam_rational, *camera, camera_px, dir_c)) return false;
    const T zero[3] = {T(0), T(0), T(0)};
    const T minus[3] = {-cam_pose[0], -cam_pose[1], -cam_pose[2]};
    ceres::AngleAxisRotatePoint(minus, dir_c, dir_w);
    ad::transformInverse(cam_pose, zero, centre);
    if (!ad::hitBoard(board, centre, dir_w, Xw)) return false;
    ad::transform(proj_pose, Xw, Xp);
    if (!ad::project(proj, proj_rational, Xp, q)) return false;
    r[0] = weight * (q[0] - double(projector_px.x));
    r[1] = weight * (q[1] - double(projector_px.y));
    return true;
  }
};

// The code residual with its Jacobian chained by hand through three small automatic
// differentiations (the camera ray over the camera's 9 intrinsics; the board point in the world
// over the board pose, the camera pose and the ray; the projector pixel over that point and the
// projector's 15 parameters) instead of one over all 36 parameters: the same derivatives at
// about a third of the arithmetic, where the bundle spends its time.
// (jacobians may be null, or any of its five blocks.)
bool evaluateCode(const CodeResidual& r, double const* const* p, double* residuals,
                  double** jacobians);

class CodeCost final
    : public ceres::SizedCostFunction<2, ad::kPoseParams, ad::kPoseParams, ad::kIntrinsics,
                                      ad::kPoseParams, ad::kIntrinsics> {
 public:
  explicit CodeCost(const CodeResidual& r) : r_(r) {}
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    return evaluateCode(r_, p, residuals, jacobians);
  }

 private:
  CodeResidual r_;
};

// Every code residual and its Jacobian computed on all cores before Ceres asks for them, each
// into its own slot, so that Ceres itself runs on one thread: its threads sum in the order they
// finish and would change the calibration's last bits run to run, while this gives the same
// numbers whatever the thread count. Attach to the problem (Problem::Options::
// evaluation_callback) and add the residuals through add().
class CodeEvaluations final : public ceres::EvaluationCallback {
 public:
  static constexpr int kJacobianSize = 2 * (3 * ad::kPoseParams + 2 * ad::kIntrinsics);
  struct Slot {
    CodeResidual residual_of;
    std::array<double*, 5> params;  // board, camera pose, camera, projector pose, projector
    double residual[2] = {0, 0};
    double jacobian[kJacobianSize] = {};  // the five blocks, row-major, one after the other
    bool ok = false;
  };
  // A cost function for Ceres that hands out slot `index`'s values.
  ceres::CostFunction* add(const CodeResidual& r, const std::array<double*, 5>& params);
  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;
  const Slot& slot(std::size_t i) const { return slots_[i]; }

 private:
  std::vector<Slot> slots_;
  bool have_values_ = false, have_jacobians_ = false;
};

}  // namespace procam::vision::bundle_residuals
