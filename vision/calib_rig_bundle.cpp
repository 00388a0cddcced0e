#include "vision/calib_rig_bundle.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>

#include "vision/calib_rig_bundle_residuals.hpp"
#include "vision/opencv_error.hpp"

namespace procam::vision {
namespace {

namespace ad = autodiff;
using namespace bundle_residuals;

constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
constexpr int kPose = ad::kPoseParams;
constexpr int kIntr = ad::kIntrinsics;

using PoseVec = ad::PoseParams;
using IntrVec = ad::Intrinsics;

// The parameters, one block per device part and per board pose.
struct State {
  std::vector<PoseVec> cam_pose, proj_pose, board;
  std::vector<IntrVec> cam_intr, proj_intr;
};

// One view in one camera: its corners, or its codes for the view's projector.
struct Group {
  int view = 0, camera = 0, projector = -1;  // projector >= 0: a code group
  int cls = 0;                               // noise class
  std::vector<cv::Point2f> obs;              // corners in the camera, or projector coordinates
  std::vector<cv::Point3f> model;            // corners: the board points
  std::vector<cv::Point2f> cam_px;           // codes: the camera pixel
  std::vector<unsigned char> keep;           // per observation: not an outlier
  bool codes() const { return projector >= 0; }
  std::size_t size() const { return obs.size(); }
};

class Bundle {
 public:
  Bundle(const BundleProblem& pb, const BundleOptions& opt) : pb_(pb), opt_(opt) {}

  std::expected<void, std::string> build();
  std::expected<BundleResult, std::string> solve();

 private:
  // Residuals of a group (2 per observation, unweighted, NaN where not finite) at a state.
  void residuals(const Group& g, const State& s, std::vector<double>& out) const;
  double cost(const State& s, std::vector<std::vector<double>>* per_group = nullptr) const;
  // The kept observations of every group (or only the corners) as a Ceres problem over the
  // parameters in `s`, each residual divided by its class's noise.
  // With `codes`, the code residuals are evaluated through it (on all cores).
  void fill(State& s, ceres::Problem& problem, bool corners_only,
            CodeEvaluations* codes = nullptr) const;
  void gate(const State& s, int round);
  void estimateNoise(const State& s);
  void report(State& s, BundleResult& out) const;

  const BundleProblem& pb_;
  const BundleOptions& opt_;
  State start_;
  std::vector<Group> groups_;
  std::vector<double> sigma_;  // per class, per axis
  std::vector<Rational> cam_rational_, proj_rational_;
  std::vector<CameraModel> cam_base_;  // each camera's model at the start (its held terms)
};

std::expected<void, std::string> Bundle::build() {
  const int ncam = static_cast<int>(pb_.cameras.size());
  const int nproj = static_cast<int>(pb_.projectors.size());
  if (ncam == 0 || !pb_.cameras[0].present)
    return std::unexpected("joint refinement: camera 0 (the surveyed frame) is not calibrated");
  for (const auto& d : pb_.cameras) {
    start_.cam_pose.push_back(ad::packPose(d.world_to_device));
    start_.cam_intr.push_back(ad::packIntrinsics(d.model));
  }
  for (const auto& d : pb_.projectors) {
    start_.proj_pose.push_back(ad::packPose(d.world_to_device));
    start_.proj_intr.push_back(ad::packIntrinsics(d.model));
  }
  const auto model = pb_.board.objectPoints();
  ProjectorCalibrationOptions dopt;
  dopt.sample_stride = opt_.code_stride;
  dopt.board_margin_squares = opt_.board_margin_squares;
  // Noise classes: corners per camera, then codes per camera-projector pair.
  auto codeClass = [&](int c, int p) { return ncam + c * nproj + p; };
  sigma_.assign(static_cast<std::size_t>(ncam + ncam * nproj), opt_.corner_sigma_px);
  for (std::size_t k = static_cast<std::size_t>(ncam); k < sigma_.size(); ++k)
    sigma_[k] = opt_.code_sigma_px;
  for (int v = 0; v < static_cast<int>(pb_.views.size()); ++v) {
    const BundleView& view = pb_.views[v];
    if (static_cast<int>(view.corners.size()) != ncam ||
        static_cast<int>(view.codes.size()) != ncam)
      return std::unexpected("joint refinement: view '" + view.name + "' has " +
                             std::to_string(view.corners.size()) + " corner sets and " +
                             std::to_string(view.codes.size()) + " code sets, expected " +
                             std::to_string(ncam) + " (one per camera)");
    start_.board.push_back(ad::packPose(view.board_to_world));
    for (int c = 0; c < ncam; ++c) {
      if (!pb_.cameras[c].present) continue;
      if (!view.corners[c].empty()) {
        if (view.corners[c].size() != model.size())
          return std::unexpected("joint refinement: view '" + view.name + "' camera '" +
                                 pb_.cameras[c].name +
                                 "': " + std::to_string(view.corners[c].size()) +
                                 " corners, expected " + std::to_string(model.size()));
        Group g;
        g.view = v;
        g.camera = c;
        g.cls = c;
        g.obs = view.corners[c];
        g.model = model;
        groups_.push_back(std::move(g));
      }
      const int p = view.projector;
      if (p < 0 || p >= nproj || !pb_.projectors[p].present || view.codes[c].col.empty()) continue;
      const Pose b2c = view.board_to_world.then(pb_.cameras[c].world_to_device);
      auto d = denseCorrespondences(pb_.cameras[c].model, b2c, pb_.board, view.codes[c], dopt);
      if (d.camera_px.size() < 50) continue;  // a sliver of the board: not worth a group
      Group g;
      g.view = v;
      g.camera = c;
      g.projector = p;
      g.cls = codeClass(c, p);
      g.obs = std::move(d.projector_px);
      g.cam_px = std::move(d.camera_px);
      groups_.push_back(std::move(g));
    }
  }
  for (auto& g : groups_) g.keep.assign(g.size(), 1);

  // The projectors' distortion terms beyond the refined ones are held at zero: their pairwise
  // fits gave them from few views.
  for (int p = 0; p < nproj; ++p)
    for (int j = 4 + std::clamp(opt_.projector_distortion, 0, 5); j < kIntr; ++j)
      start_.proj_intr[p][j] = 0;
  for (const auto& d : pb_.cameras) {
    cam_rational_.emplace_back(d.model);
    cam_base_.push_back(d.model);
  }
  for (const auto& d : pb_.projectors) proj_rational_.emplace_back(d.model);
  if (groups_.empty()) return std::unexpected("joint refinement: no observations");
  return {};
}

void Bundle::residuals(const Group& g, const State& s, std::vector<double>& out) const {
  out.resize(2 * g.size());
  const CameraModel cam = ad::unpackIntrinsics(pb_.cameras[g.camera].model, s.cam_intr[g.camera]);
  const Pose w2c = ad::unpackPose(s.cam_pose[g.camera]);
  const Pose b2c = ad::unpackPose(s.board[g.view]).then(w2c);
  if (!g.codes()) {
    for (std::size_t i = 0; i < g.size(); ++i) {
      const cv::Point3f& o = g.model[i];
      const cv::Point2d q = cam.project(b2c.apply({o.x, o.y, o.z}));
      out[2 * i] = q.x - g.obs[i].x;
      out[2 * i + 1] = q.y - g.obs[i].y;
    }
    return;
  }
  const CameraModel proj =
      ad::unpackIntrinsics(pb_.projectors[g.projector].model, s.proj_intr[g.projector]);
  const Pose c2p = w2c.inverse().then(ad::unpackPose(s.proj_pose[g.projector]));
  // The board plane in the camera frame: normal n (the board's z axis), n . X = nd.
  const cv::Vec3d n(b2c.R(0, 2), b2c.R(1, 2), b2c.R(2, 2));
  const double nd = n.dot(b2c.T);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const cv::Vec3d r = cam.ray(g.cam_px[i]);
    const double t = nd / n.dot(r);
    const cv::Point2d q = proj.project(c2p.apply(t * r));
    out[2 * i] = q.x - g.obs[i].x;
    out[2 * i + 1] = q.y - g.obs[i].y;
  }
}

double Bundle::cost(const State& s, std::vector<std::vector<double>>* per_group) const {
  std::vector<double> part(groups_.size(), 0);
  std::vector<std::vector<double>> local(groups_.size());
  auto& res = per_group ? *per_group : local;
  res.resize(groups_.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(groups_.size())), [&](const cv::Range& r) {
    for (int k = r.start; k < r.end; ++k) {
      const Group& g = groups_[k];
      residuals(g, s, res[k]);
      const double w = 1.0 / sigma_[g.cls];
      double sum = 0;
      for (std::size_t i = 0; i < g.size(); ++i) {
        if (!g.keep[i]) continue;
        const double a = res[k][2 * i] * w, b = res[k][2 * i + 1] * w;
        sum += a * a + b * b;
      }
      part[k] = sum;
    }
  });
  double total = 0;
  for (double p : part) total += p;  // in group order: the same sum every run
  return std::isfinite(total) ? total : kUnknown;
}

void Bundle::fill(State& s, ceres::Problem& problem, bool corners_only,
                  CodeEvaluations* codes) const {
  for (const Group& g : groups_) {
    if (corners_only && g.codes()) continue;
    const double w = 1.0 / sigma_[g.cls];
    double* board = s.board[g.view].data();
    double* cam_pose = s.cam_pose[g.camera].data();
    double* cam = s.cam_intr[g.camera].data();
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (!g.keep[i]) continue;
      if (!g.codes()) {
        problem.AddResidualBlock(
            new ceres::AutoDiffCostFunction<CornerResidual, 2, kPose, kPose, kIntr>(
                new CornerResidual{g.model[i], g.obs[i], w, cam_rational_[g.camera].get()}),
            nullptr, board, cam_pose, cam);
        continue;
      }
      const CodeResidual r{g.cam_px[i],
                           g.obs[i],
                           w,
                           &cam_base_[g.camera],
                           cam_rational_[g.camera].get(),
                           proj_rational_[g.projector].get()};
      const std::array<double*, 5> params = {board, cam_pose, cam, s.proj_pose[g.projector].data(),
                                             s.proj_intr[g.projector].data()};
      problem.AddResidualBlock(codes ? codes->add(r, params) : new CodeCost(r), nullptr, params[0],
                               params[1], params[2], params[3], params[4]);
    }
  }
  // What is held: camera 0's pose (the surveyed frame), the intrinsics when not refined, the
  // distortion terms beyond the refined ones.
  auto hold = [&](double* block, bool fixed) {
    if (problem.HasParameterBlock(block) && fixed) problem.SetParameterBlockConstant(block);
  };
  auto holdTerms = [&](double* block, int refined) {
    if (!problem.HasParameterBlock(block) || problem.IsParameterBlockConstant(block)) return;
    std::vector<int> held;
    for (int j = 4 + std::clamp(refined, 0, 5); j < kIntr; ++j) held.push_back(j);
    if (!held.empty()) problem.SetManifold(block, new ceres::SubsetManifold(kIntr, held));
  };
  for (std::size_t c = 0; c < pb_.cameras.size(); ++c) {
    hold(s.cam_pose[c].data(), pb_.cameras[c].fix_pose);
    hold(s.cam_intr[c].data(), !opt_.refine_camera_intrinsics);
    holdTerms(s.cam_intr[c].data(), opt_.camera_distortion);
  }
  for (std::size_t p = 0; p < pb_.projectors.size(); ++p) {
    hold(s.proj_pose[p].data(), pb_.projectors[p].fix_pose);
    hold(s.proj_intr[p].data(), !opt_.refine_projector_intrinsics);
    holdTerms(s.proj_intr[p].data(), opt_.projector_distortion);
  }
}

// Drops the observations whose residual is far from their class's: the first round against the
// start (whose cross-pair residuals can reach a pixel: the pairs did not see each other), then
// against the noise as estimated.
void Bundle::gate(const State& s, int round) {
  std::vector<std::vector<double>> res;
  cost(s, &res);
  std::vector<std::vector<double>> dist(sigma_.size());
  for (std::size_t k = 0; k < groups_.size(); ++k)
    for (std::size_t i = 0; i < groups_[k].size(); ++i)
      if (const double e = std::hypot(res[k][2 * i], res[k][2 * i + 1]); std::isfinite(e))
        dist[groups_[k].cls].push_back(e);
  std::vector<double> limit(sigma_.size(), 0);
  for (std::size_t c = 0; c < sigma_.size(); ++c) {
    auto& d = dist[c];
    if (d.empty()) continue;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    const double median = d[d.size() / 2];
    limit[c] = round == 0 ? std::max(opt_.first_gate_px, opt_.first_gate_factor * median)
                          : opt_.outlier_sigmas * sigma_[c];
  }
  for (std::size_t k = 0; k < groups_.size(); ++k) {
    Group& g = groups_[k];
    for (std::size_t i = 0; i < g.size(); ++i) {
      const double e = std::hypot(res[k][2 * i], res[k][2 * i + 1]);
      g.keep[i] = std::isfinite(e) && e <= limit[g.cls];
    }
  }
}

// Each class's noise per axis: the RMS of its kept residuals.
void Bundle::estimateNoise(const State& s) {
  std::vector<std::vector<double>> res;
  cost(s, &res);
  std::vector<double> sum(sigma_.size(), 0);
  std::vector<std::size_t> cnt(sigma_.size(), 0);
  for (std::size_t k = 0; k < groups_.size(); ++k)
    for (std::size_t i = 0; i < groups_[k].size(); ++i)
      if (groups_[k].keep[i]) {
        sum[groups_[k].cls] +=
            res[k][2 * i] * res[k][2 * i] + res[k][2 * i + 1] * res[k][2 * i + 1];
        cnt[groups_[k].cls] += 2;
      }
  for (std::size_t c = 0; c < sigma_.size(); ++c)
    if (cnt[c] > 20) sigma_[c] = std::max(std::sqrt(sum[c] / double(cnt[c])), 1e-3);
}

std::expected<BundleResult, std::string> Bundle::solve() {
  BundleResult out;
  State s = start_;
  for (int round = 0; round < std::max(1, opt_.rounds); ++round) {
    if (round == 0 || opt_.estimate_noise) {
      if (round > 0) estimateNoise(s);
      gate(s, round);
      if (round > 0) estimateNoise(s);  // the RMS of what is kept
    }
    const double c0 = cost(s);
    if (!std::isfinite(c0)) return std::unexpected("joint refinement: the start reprojects to NaN");
    out.initial_cost = c0;
    CodeEvaluations codes;
    ceres::Problem::Options problem_options;
    problem_options.evaluation_callback = &codes;
    ceres::Problem problem(problem_options);
    fill(s, problem, false, &codes);
    ceres::Solver::Options options;
    // Each board pose moves only its own view's residuals: Ceres eliminates them first (Schur
    // complement), leaving a dense system over the devices (under 120 parameters for a unit).
    // The elimination order is Ceres's own, which follows the order the blocks were added (an
    // ordering given here would be sorted by address, and change the last bits run to run).
    options.linear_solver_type = ceres::DENSE_SCHUR;
    options.max_num_iterations = opt_.max_iterations;
    options.function_tolerance = 1e-9;
    options.logging_type = ceres::SILENT;
    // The pairwise start is close: begin near Gauss-Newton (Ceres's default radius, 1e4, took
    // twice the iterations to the same solution on the shipped unit).
    options.initial_trust_region_radius = 1e6;
    // One thread: Ceres's threads sum in whatever order they finish, and the calibration files
    // are to come out the same, bit for bit, every run (the code residuals, most of the work,
    // are computed on all cores by CodeEvaluations).
    options.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (summary.termination_type == ceres::FAILURE || !summary.IsSolutionUsable())
      return std::unexpected("joint refinement: " + summary.message);
    out.iterations += summary.num_successful_steps + summary.num_unsuccessful_steps;
    out.final_cost = 2 * summary.final_cost;  // Ceres halves the sum of squares
  }
  report(s, out);
  return out;
}

// Centre and orientation uncertainty of one pose block from its 6x6 covariance.
void poseSigma(const PoseVec& pv, const cv::Mat& cov, double& pos, double& depth, double& rot) {
  const Pose p0 = ad::unpackPose(pv);
  cv::Mat Jc(3, kPose, CV_64F), Jr(3, kPose, CV_64F);
  for (int j = 0; j < kPose; ++j) {
    PoseVec q = pv;
    const double h = 1e-7 * (1.0 + std::abs(q[j]));
    q[j] += h;
    const Pose p1 = ad::unpackPose(q);
    const cv::Vec3d dc = (p1.centreOfTarget() - p0.centreOfTarget()) / h;
    // The small rotation between the two (cv::Rodrigues returns zero below 1e-5 rad).
    const cv::Matx33d d = p1.R * p0.R.t();
    const cv::Vec3d w(0.5 * (d(2, 1) - d(1, 2)), 0.5 * (d(0, 2) - d(2, 0)),
                      0.5 * (d(1, 0) - d(0, 1)));
    for (int i = 0; i < 3; ++i) {
      Jc.at<double>(i, j) = dc[i];
      Jr.at<double>(i, j) = w[i] / h;
    }
  }
  const cv::Mat Cc = Jc * cov * Jc.t(), Cr = Jr * cov * Jr.t();
  pos = std::sqrt(cv::trace(Cc)[0]);
  rot = std::sqrt(cv::trace(Cr)[0]) * 180.0 / CV_PI;
  const cv::Mat z = (cv::Mat_<double>(3, 1) << p0.R(2, 0), p0.R(2, 1), p0.R(2, 2));
  depth = std::sqrt(cv::Mat(z.t() * Cc * z).at<double>(0));
}

// The covariance of every free 6-parameter block (the poses): the pseudo-inverse of J^T J over
// all free parameters, the residuals being normalised by their noise, read at the block's
// columns. ceres::Covariance factors the whole Jacobian by sparse QR instead, about 1 s for the
// unit's 60,000 residuals (measured), against 0.1 s for this 300x300 normal matrix.
std::map<const double*, cv::Mat> poseCovariances(ceres::Problem& problem) {
  std::vector<double*> blocks;
  problem.GetParameterBlocks(&blocks);
  std::erase_if(blocks, [&](double* b) { return problem.IsParameterBlockConstant(b); });
  ceres::Problem::EvaluateOptions eval;
  eval.parameter_blocks = blocks;
  ceres::CRSMatrix J;
  if (!problem.Evaluate(eval, nullptr, nullptr, nullptr, &J)) return {};
  cv::Mat H = cv::Mat::zeros(J.num_cols, J.num_cols, CV_64F);
  for (int r = 0; r < J.num_rows; ++r)
    for (int a = J.rows[r]; a < J.rows[r + 1]; ++a) {
      double* row = H.ptr<double>(J.cols[a]);
      for (int b = J.rows[r]; b < J.rows[r + 1]; ++b) row[J.cols[b]] += J.values[a] * J.values[b];
    }
  cv::Mat C;
  cv::invert(H, C, cv::DECOMP_SVD);  // gauge freedoms left in the data stay finite
  std::map<const double*, cv::Mat> out;
  int col = 0;
  for (double* b : blocks) {
    const int size = problem.ParameterBlockTangentSize(b);
    if (problem.ParameterBlockSize(b) == kPose && size == kPose)
      out[b] = C(cv::Rect(col, col, kPose, kPose)).clone();
    col += size;
  }
  return out;
}

void Bundle::report(State& s, BundleResult& out) const {
  out.cameras = pb_.cameras;
  out.projectors = pb_.projectors;
  for (std::size_t c = 0; c < out.cameras.size(); ++c) {
    if (!out.cameras[c].present) continue;
    out.cameras[c].world_to_device = ad::unpackPose(s.cam_pose[c]);
    out.cameras[c].model = ad::unpackIntrinsics(pb_.cameras[c].model, s.cam_intr[c]);
  }
  for (std::size_t p = 0; p < out.projectors.size(); ++p) {
    if (!out.projectors[p].present) continue;
    out.projectors[p].world_to_device = ad::unpackPose(s.proj_pose[p]);
    out.projectors[p].model = ad::unpackIntrinsics(pb_.projectors[p].model, s.proj_intr[p]);
  }
  for (const auto& b : s.board) out.board_to_world.push_back(ad::unpackPose(b));

  out.camera_reports.resize(pb_.cameras.size());
  out.projector_reports.resize(pb_.projectors.size());
  for (std::size_t c = 0; c < pb_.cameras.size(); ++c)
    out.camera_reports[c].name = pb_.cameras[c].name;
  for (std::size_t p = 0; p < pb_.projectors.size(); ++p)
    out.projector_reports[p].name = pb_.projectors[p].name;
  std::vector<std::vector<double>> res;
  cost(s, &res);
  std::vector<double> cam_sq(pb_.cameras.size(), 0), proj_sq(pb_.projectors.size(), 0);
  std::vector<std::vector<char>> cam_views(pb_.cameras.size(),
                                           std::vector<char>(pb_.views.size(), 0));
  std::vector<std::vector<char>> proj_views(pb_.projectors.size(),
                                            std::vector<char>(pb_.views.size(), 0));
  double corner_sq = 0, code_sq = 0;
  for (std::size_t k = 0; k < groups_.size(); ++k) {
    const Group& g = groups_[k];
    for (std::size_t i = 0; i < g.size(); ++i) {
      if (!g.keep[i]) {
        ++out.outliers;
        continue;
      }
      const double e2 = res[k][2 * i] * res[k][2 * i] + res[k][2 * i + 1] * res[k][2 * i + 1];
      if (g.codes()) {
        ++out.codes;
        code_sq += e2;
        proj_sq[g.projector] += e2;
        ++out.projector_reports[g.projector].codes;
        ++out.camera_reports[g.camera].codes;
        proj_views[g.projector][g.view] = 1;
      } else {
        ++out.corners;
        corner_sq += e2;
        cam_sq[g.camera] += e2;
        ++out.camera_reports[g.camera].corners;
        cam_views[g.camera][g.view] = 1;
      }
    }
  }
  auto rms = [](double sq, std::size_t n) { return n ? std::sqrt(sq / double(n)) : 0.0; };
  out.corner_rms_px = rms(corner_sq, out.corners);
  out.code_rms_px = rms(code_sq, out.codes);
  for (std::size_t c = 0; c < pb_.cameras.size(); ++c) {
    auto& r = out.camera_reports[c];
    r.rms_px = rms(cam_sq[c], r.corners);
    r.views = static_cast<int>(std::count(cam_views[c].begin(), cam_views[c].end(), 1));
  }
  for (std::size_t p = 0; p < pb_.projectors.size(); ++p) {
    auto& r = out.projector_reports[p];
    r.rms_px = rms(proj_sq[p], r.codes);
    r.views = static_cast<int>(std::count(proj_views[p].begin(), proj_views[p].end(), 1));
  }

  // Conditioning: the devices' poses' covariance from all data and from the corners alone.
  const auto poseSigmas = [&](bool corners_only, auto&& write) {
    State at = s;
    ceres::Problem problem;
    fill(at, problem, corners_only);
    const auto covariance = poseCovariances(problem);
    auto sigma = [&](const PoseVec& pv, double& pos, double& depth, double& rot) {
      const auto it = covariance.find(pv.data());
      if (it == covariance.end()) {
        pos = depth = rot = kUnknown;
        return;
      }
      poseSigma(pv, it->second, pos, depth, rot);
    };
    write(at, sigma);
  };
  poseSigmas(false, [&](const State& at, auto&& sigma) {
    for (std::size_t c = 0; c < pb_.cameras.size(); ++c) {
      auto& r = out.camera_reports[c];
      sigma(at.cam_pose[c], r.sigma_position_mm, r.sigma_depth_mm, r.sigma_rotation_deg);
    }
    for (std::size_t p = 0; p < pb_.projectors.size(); ++p) {
      auto& r = out.projector_reports[p];
      sigma(at.proj_pose[p], r.sigma_position_mm, r.sigma_depth_mm, r.sigma_rotation_deg);
      r.sigma_position_corners_only_mm = r.sigma_rotation_corners_only_deg = kUnknown;
    }
  });
  poseSigmas(true, [&](const State& at, auto&& sigma) {
    for (std::size_t c = 0; c < pb_.cameras.size(); ++c) {
      auto& r = out.camera_reports[c];
      double depth = 0;
      sigma(at.cam_pose[c], r.sigma_position_corners_only_mm, depth,
            r.sigma_rotation_corners_only_deg);
    }
  });
}

}  // namespace

std::expected<BundleResult, std::string> refineUnitBundle(const BundleProblem& problem,
                                                          const BundleOptions& options) {
  Bundle b(problem, options);
  if (auto r = b.build(); !r) return std::unexpected(r.error());
  try {
    return b.solve();
  } catch (const cv::Exception& e) {
    return std::unexpected("joint refinement: " + openCvRefusal(e));
  }
}

}  // namespace procam::vision
