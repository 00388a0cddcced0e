#include "vision/calib_rig_bundle_residuals.hpp"

#include <algorithm>

namespace procam::vision::bundle_residuals {

namespace {

constexpr int kPose = ad::kPoseParams;
constexpr int kIntr = ad::kIntrinsics;

// out (2 x cols) = w * A (2 x 3) * B (3 x cols), B's columns taken from Jet parts
// [first, first + cols).
template <typename JetB>
void chain(double w, const double A[2][3], const JetB* B, int first, int cols, double* out) {
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < cols; ++c)
      out[r * cols + c] = w * (A[r][0] * B[0].v[first + c] + A[r][1] * B[1].v[first + c] +
                               A[r][2] * B[2].v[first + c]);
}

}  // namespace

bool evaluateCode(const CodeResidual& r_, double const* const* p, double* residuals,
                  double** jacobians) {
  if (!jacobians) return r_(p[0], p[1], p[2], p[3], p[4], residuals);
  const double *board = p[0], *cam_pose = p[1], *cam = p[2], *proj_pose = p[3], *proj = p[4];

  // 1. The camera ray over the camera's intrinsics.
  using J9 = ceres::Jet<double, kIntr>;
  J9 ci[kIntr], ray[3];
  for (int i = 0; i < kIntr; ++i) ci[i] = J9(cam[i], i);
  if (!ad::ray(ci, r_.cam_rational, *r_.camera, r_.camera_px, ray)) return false;

  // 2. The board point in the world over (board pose, camera pose, ray x and y).
  using J14 = ceres::Jet<double, 2 * kPose + 2>;
  J14 b[kPose], cp[kPose];
  for (int i = 0; i < kPose; ++i) {
    b[i] = J14(board[i], i);
    cp[i] = J14(cam_pose[i], kPose + i);
  }
  const J14 dir_c[3] = {J14(ray[0].a, 2 * kPose), J14(ray[1].a, 2 * kPose + 1), J14(1.0)};
  const J14 zero[3] = {J14(0.0), J14(0.0), J14(0.0)};
  const J14 minus[3] = {-cp[0], -cp[1], -cp[2]};
  J14 dir_w[3], centre[3], Xw[3];
  ceres::AngleAxisRotatePoint(minus, dir_c, dir_w);
  ad::transformInverse(cp, zero, centre);
  if (!ad::hitBoard(b, centre, dir_w, Xw)) return false;

  // 3. The projector pixel over (the world point, projector pose, projector intrinsics).
  using J18 = ceres::Jet<double, 3 + kPose + kIntr>;
  J18 x[3], pp[kPose], pi[kIntr], Xp[3], q[2];
  for (int i = 0; i < 3; ++i) x[i] = J18(Xw[i].a, i);
  for (int i = 0; i < kPose; ++i) pp[i] = J18(proj_pose[i], 3 + i);
  for (int i = 0; i < kIntr; ++i) pi[i] = J18(proj[i], 3 + kPose + i);
  ad::transform(pp, x, Xp);
  if (!ad::project(pi, r_.proj_rational, Xp, q)) return false;

  const double w = r_.weight;
  residuals[0] = w * (q[0].a - double(r_.projector_px.x));
  residuals[1] = w * (q[1].a - double(r_.projector_px.y));
  const double dq_dx[2][3] = {{q[0].v[0], q[0].v[1], q[0].v[2]}, {q[1].v[0], q[1].v[1], q[1].v[2]}};
  if (jacobians[0]) chain(w, dq_dx, Xw, 0, kPose, jacobians[0]);
  if (jacobians[1]) chain(w, dq_dx, Xw, kPose, kPose, jacobians[1]);
  if (jacobians[2]) {
    // d q / d ray (2 x 2) through the world point, then d ray / d intrinsics.
    double dq_dray[2][2];
    for (int r = 0; r < 2; ++r)
      for (int k = 0; k < 2; ++k)
        dq_dray[r][k] = dq_dx[r][0] * Xw[0].v[2 * kPose + k] +
                        dq_dx[r][1] * Xw[1].v[2 * kPose + k] + dq_dx[r][2] * Xw[2].v[2 * kPose + k];
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < kIntr; ++c)
        jacobians[2][r * kIntr + c] =
            w * (dq_dray[r][0] * ray[0].v[c] + dq_dray[r][1] * ray[1].v[c]);
  }
  for (int r = 0; r < 2; ++r) {
    if (jacobians[3])
      for (int c = 0; c < kPose; ++c) jacobians[3][r * kPose + c] = w * q[r].v[3 + c];
    if (jacobians[4])
      for (int c = 0; c < kIntr; ++c) jacobians[4][r * kIntr + c] = w * q[r].v[3 + kPose + c];
  }
  return true;
}

namespace {

constexpr int kBlockSizes[5] = {kPose, kPose, kIntr, kPose, kIntr};

// Slot `index` of the evaluations, for Ceres.
class CachedCodeCost final : public ceres::SizedCostFunction<2, kPose, kPose, kIntr, kPose, kIntr> {
 public:
  CachedCodeCost(const CodeEvaluations& e, std::size_t index) : e_(e), index_(index) {}
  bool Evaluate(double const* const*, double* residuals, double** jacobians) const override {
    const auto& s = e_.slot(index_);
    if (!s.ok) return false;
    residuals[0] = s.residual[0];
    residuals[1] = s.residual[1];
    if (!jacobians) return true;
    const double* from = s.jacobian;
    for (int b = 0; b < 5; ++b) {
      if (jacobians[b]) std::copy(from, from + 2 * kBlockSizes[b], jacobians[b]);
      from += 2 * kBlockSizes[b];
    }
    return true;
  }

 private:
  const CodeEvaluations& e_;
  std::size_t index_;
};

}  // namespace

ceres::CostFunction* CodeEvaluations::add(const CodeResidual& r,
                                          const std::array<double*, 5>& params) {
  slots_.push_back(Slot{r, params});
  have_values_ = have_jacobians_ = false;
  return new CachedCodeCost(*this, slots_.size() - 1);
}

void CodeEvaluations::PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) {
  if (!new_evaluation_point && have_values_ && (have_jacobians_ || !evaluate_jacobians)) return;
  cv::parallel_for_(cv::Range(0, static_cast<int>(slots_.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      Slot& s = slots_[static_cast<std::size_t>(i)];
      double* jac[5];
      double* to = s.jacobian;
      for (int b = 0; b < 5; ++b) {
        jac[b] = to;
        to += 2 * kBlockSizes[b];
      }
      const double* params[5] = {s.params[0], s.params[1], s.params[2], s.params[3], s.params[4]};
      s.ok = evaluateCode(s.residual_of, params, s.residual, evaluate_jacobians ? jac : nullptr);
    }
  });
  have_values_ = true;
  have_jacobians_ = evaluate_jacobians;
}

}  // namespace procam::vision::bundle_residuals
