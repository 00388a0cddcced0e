#include "vision/calib_rig_bundle.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>

#include <opencv2/calib3d.hpp>

namespace procam::vision {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kPose = 6;  // Rodrigues vector, translation
constexpr int kIntr = 9;  // fx fy cx cy k1 k2 p1 p2 k3
constexpr int kNoBlock = -1;

using PoseVec = std::array<double, kPose>;
using IntrVec = std::array<double, kIntr>;

PoseVec packPose(const Pose& p) {
  const cv::Vec3d r = p.rodrigues();
  return {r[0], r[1], r[2], p.T[0], p.T[1], p.T[2]};
}
Pose unpackPose(const PoseVec& v) {
  return Pose::fromRodrigues({v[0], v[1], v[2]}, {v[3], v[4], v[5]});
}
IntrVec packIntr(const CameraModel& m) {
  return {m.fx(), m.fy(), m.cx(), m.cy(), m.dist[0], m.dist[1], m.dist[2], m.dist[3], m.dist[4]};
}
// The model with its focal lengths, principal point and first five coefficients replaced (any
// further coefficients of a rational model are held).
CameraModel unpackIntr(const CameraModel& base, const IntrVec& v) {
  CameraModel m = base;
  m.K = cv::Matx33d(v[0], 0, v[2], 0, v[1], v[3], 0, 0, 1);
  for (int i = 0; i < 5; ++i) m.dist[i] = v[4 + i];
  m.dist_count = std::max(m.dist_count, 5);
  return m;
}

// The parameters, one block per device part and per board pose.
struct State {
  std::vector<PoseVec> cam_pose, proj_pose, board;
  std::vector<IntrVec> cam_intr, proj_intr;
};

enum class Kind { kCamPose, kCamIntr, kProjPose, kProjIntr, kBoard };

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

struct Block {
  Kind kind;
  int index;
  int size;
};

class Bundle {
 public:
  Bundle(const BundleProblem& pb, const BundleOptions& opt) : pb_(pb), opt_(opt) {}

  std::expected<void, std::string> build();
  std::expected<BundleResult, std::string> solve();

 private:
  // Residuals of a group (2 per observation, unweighted, NaN where not finite) at the state
  // with one block replaced (for the Jacobian), rays recomputed when the camera's lens moves.
  void residuals(const Group& g, const State& s, std::vector<double>& out,
                 const std::vector<cv::Vec3d>* rays = nullptr) const;
  void rays(const Group& g, const State& s, std::vector<cv::Vec3d>& out) const;
  double cost(const State& s, std::vector<std::vector<double>>* per_group = nullptr) const;
  struct Normal {
    cv::Mat U, gG;                  // devices
    std::vector<cv::Mat> V, W, gb;  // per view: 6x6, Gx6, 6x1
    double cost = 0;
  };
  Normal normal(const State& s, bool corners_only = false) const;
  std::expected<State, std::string> step(const State& s, const Normal& n, double lambda) const;
  cv::Mat schur(const Normal& n, double lambda, cv::Mat* rhs) const;
  std::vector<Block> blocks(const Group& g) const;
  int globalOffset(Kind k, int index) const;
  double* blockData(State& s, Kind k, int index) const;
  void gate(const State& s, int round);
  void estimateNoise(const State& s);
  void report(const State& s, BundleResult& out) const;

  const BundleProblem& pb_;
  const BundleOptions& opt_;
  State start_;
  std::vector<Group> groups_;
  std::vector<double> sigma_;  // per class, per axis
  std::vector<int> cam_pose_off_, cam_intr_off_, proj_pose_off_, proj_intr_off_;
  int G_ = 0;                   // device parameters
  std::vector<char> held_;      // per device parameter: a held distortion term
  std::vector<int> view_used_;  // per view: has a group
};

int Bundle::globalOffset(Kind k, int i) const {
  switch (k) {
    case Kind::kCamPose:
      return cam_pose_off_[i];
    case Kind::kCamIntr:
      return cam_intr_off_[i];
    case Kind::kProjPose:
      return proj_pose_off_[i];
    case Kind::kProjIntr:
      return proj_intr_off_[i];
    case Kind::kBoard:
      return kNoBlock;
  }
  return kNoBlock;
}

double* Bundle::blockData(State& s, Kind k, int i) const {
  switch (k) {
    case Kind::kCamPose:
      return s.cam_pose[i].data();
    case Kind::kCamIntr:
      return s.cam_intr[i].data();
    case Kind::kProjPose:
      return s.proj_pose[i].data();
    case Kind::kProjIntr:
      return s.proj_intr[i].data();
    case Kind::kBoard:
      return s.board[i].data();
  }
  return nullptr;
}

// The group's free blocks: its board pose first, then the devices' parts that are not held.
std::vector<Block> Bundle::blocks(const Group& g) const {
  std::vector<Block> b{{Kind::kBoard, g.view, kPose}};
  if (cam_pose_off_[g.camera] != kNoBlock) b.push_back({Kind::kCamPose, g.camera, kPose});
  if (cam_intr_off_[g.camera] != kNoBlock) b.push_back({Kind::kCamIntr, g.camera, kIntr});
  if (g.codes()) {
    if (proj_pose_off_[g.projector] != kNoBlock) b.push_back({Kind::kProjPose, g.projector, kPose});
    if (proj_intr_off_[g.projector] != kNoBlock) b.push_back({Kind::kProjIntr, g.projector, kIntr});
  }
  return b;
}

std::expected<void, std::string> Bundle::build() {
  const int ncam = static_cast<int>(pb_.cameras.size());
  const int nproj = static_cast<int>(pb_.projectors.size());
  if (ncam == 0 || !pb_.cameras[0].present)
    return std::unexpected("joint refinement: camera 0 (the surveyed frame) is not calibrated");
  for (const auto& d : pb_.cameras) {
    start_.cam_pose.push_back(packPose(d.world_to_device));
    start_.cam_intr.push_back(packIntr(d.model));
  }
  for (const auto& d : pb_.projectors) {
    start_.proj_pose.push_back(packPose(d.world_to_device));
    start_.proj_intr.push_back(packIntr(d.model));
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
    start_.board.push_back(packPose(view.board_to_world));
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

  // Only the parts something observes become parameters.
  view_used_.assign(pb_.views.size(), 0);
  std::vector<char> cam_seen(static_cast<std::size_t>(ncam), 0),
      proj_seen(static_cast<std::size_t>(nproj), 0);
  for (const auto& g : groups_) {
    view_used_[g.view] = 1;
    cam_seen[g.camera] = 1;
    if (g.codes()) proj_seen[g.projector] = 1;
  }
  auto assign = [&](bool free, int size) {
    if (!free) return kNoBlock;
    const int o = G_;
    G_ += size;
    return o;
  };
  for (int c = 0; c < ncam; ++c) {
    cam_pose_off_.push_back(assign(cam_seen[c] && !pb_.cameras[c].fix_pose, kPose));
    cam_intr_off_.push_back(assign(cam_seen[c] && opt_.refine_camera_intrinsics, kIntr));
  }
  for (int p = 0; p < nproj; ++p) {
    proj_pose_off_.push_back(assign(proj_seen[p] && !pb_.projectors[p].fix_pose, kPose));
    proj_intr_off_.push_back(assign(proj_seen[p] && opt_.refine_projector_intrinsics, kIntr));
  }
  // Distortion terms beyond the refined ones are held (at zero for the projectors, whose
  // pairwise fits gave them from few views).
  held_.assign(static_cast<std::size_t>(G_), 0);
  auto hold = [&](int off, int refined, IntrVec* v) {
    for (int j = 4 + std::clamp(refined, 0, 5); j < kIntr; ++j) {
      if (off >= 0) held_[off + j] = 1;
      if (v) (*v)[j] = 0;
    }
  };
  for (int c = 0; c < ncam; ++c) hold(cam_intr_off_[c], opt_.camera_distortion, nullptr);
  for (int p = 0; p < nproj; ++p)
    if (proj_seen[p]) hold(proj_intr_off_[p], opt_.projector_distortion, &start_.proj_intr[p]);
  if (groups_.empty()) return std::unexpected("joint refinement: no observations");
  return {};
}

void Bundle::rays(const Group& g, const State& s, std::vector<cv::Vec3d>& out) const {
  const CameraModel cam = unpackIntr(pb_.cameras[g.camera].model, s.cam_intr[g.camera]);
  out.resize(g.cam_px.size());
  for (std::size_t i = 0; i < g.cam_px.size(); ++i) out[i] = cam.ray(g.cam_px[i]);
}

// `rays`: the code samples' camera rays at this state's lens, when known (they cost a Newton
// solve each and do not change unless the camera's lens does).
void Bundle::residuals(const Group& g, const State& s, std::vector<double>& out,
                       const std::vector<cv::Vec3d>* rays) const {
  out.resize(2 * g.size());
  const CameraModel cam = unpackIntr(pb_.cameras[g.camera].model, s.cam_intr[g.camera]);
  const Pose w2c = unpackPose(s.cam_pose[g.camera]);
  const Pose b2c = unpackPose(s.board[g.view]).then(w2c);
  if (!g.codes()) {
    for (std::size_t i = 0; i < g.size(); ++i) {
      const cv::Point3f& o = g.model[i];
      const cv::Point2d q = cam.project(b2c.apply({o.x, o.y, o.z}));
      out[2 * i] = q.x - g.obs[i].x;
      out[2 * i + 1] = q.y - g.obs[i].y;
    }
    return;
  }
  const CameraModel proj = unpackIntr(pb_.projectors[g.projector].model, s.proj_intr[g.projector]);
  const Pose c2p = w2c.inverse().then(unpackPose(s.proj_pose[g.projector]));
  // The board plane in the camera frame: normal n (the board's z axis), n . X = nd.
  const cv::Vec3d n(b2c.R(0, 2), b2c.R(1, 2), b2c.R(2, 2));
  const double nd = n.dot(b2c.T);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const cv::Vec3d r = rays ? (*rays)[i] : cam.ray(g.cam_px[i]);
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
  return std::isfinite(total) ? total : kNaN;
}

Bundle::Normal Bundle::normal(const State& s, bool corners_only) const {
  struct Local {
    cv::Mat H, g;
    std::vector<Block> blocks;
    double cost = 0;
  };
  std::vector<Local> loc(groups_.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(groups_.size())), [&](const cv::Range& rg) {
    std::vector<double> r0, r1;
    std::vector<cv::Vec3d> ray0;
    for (int k = rg.start; k < rg.end; ++k) {
      const Group& g = groups_[k];
      Local& L = loc[k];
      if (corners_only && g.codes()) continue;
      L.blocks = blocks(g);
      int cols = 0;
      for (const auto& b : L.blocks) cols += b.size;
      if (g.codes()) rays(g, s, ray0);
      residuals(g, s, r0, g.codes() ? &ray0 : nullptr);
      const double w = 1.0 / sigma_[g.cls];
      const int rows = static_cast<int>(r0.size());
      cv::Mat J(rows, cols, CV_64F, cv::Scalar(0));
      cv::Mat r(rows, 1, CV_64F);
      for (int i = 0; i < rows; ++i) {
        const bool ok = g.keep[static_cast<std::size_t>(i / 2)] && std::isfinite(r0[i]);
        r.at<double>(i) = ok ? w * r0[i] : 0;
        L.cost += ok ? (w * r0[i]) * (w * r0[i]) : 0;
      }
      int col = 0;
      State q = s;
      for (const auto& b : L.blocks) {
        double* p = blockData(q, b.kind, b.index);
        const int go = globalOffset(b.kind, b.index);
        for (int j = 0; j < b.size; ++j, ++col) {
          if (go >= 0 && held_[go + j]) continue;  // its column stays zero
          const double keep = p[j];
          const double h = 1e-7 * (1.0 + std::abs(keep));
          p[j] = keep + h;
          const bool lens = b.kind == Kind::kCamIntr;
          residuals(g, q, r1, g.codes() && !lens ? &ray0 : nullptr);
          p[j] = keep;
          for (int i = 0; i < rows; ++i) {
            if (r.at<double>(i) == 0 && !(g.keep[static_cast<std::size_t>(i / 2)])) continue;
            const double d = w * (r1[i] - r0[i]) / h;
            if (std::isfinite(d) && std::isfinite(r0[i])) J.at<double>(i, col) = d;
          }
        }
      }
      cv::mulTransposed(J, L.H, true);
      L.g = J.t() * r;
    }
  });
  Normal n;
  n.U = cv::Mat::zeros(G_, G_, CV_64F);
  n.gG = cv::Mat::zeros(G_, 1, CV_64F);
  const std::size_t V = pb_.views.size();
  for (std::size_t v = 0; v < V; ++v) {
    n.V.push_back(cv::Mat::zeros(kPose, kPose, CV_64F));
    n.W.push_back(cv::Mat::zeros(G_, kPose, CV_64F));
    n.gb.push_back(cv::Mat::zeros(kPose, 1, CV_64F));
  }
  for (std::size_t k = 0; k < groups_.size(); ++k) {
    const Local& L = loc[k];
    if (L.H.empty()) continue;
    n.cost += L.cost;
    const int v = groups_[k].view;
    int ra = 0;
    for (const auto& a : L.blocks) {
      const int ga = globalOffset(a.kind, a.index);
      int rb = 0;
      for (const auto& b : L.blocks) {
        const int gbo = globalOffset(b.kind, b.index);
        const cv::Mat h = L.H(cv::Rect(rb, ra, b.size, a.size));
        if (ga >= 0 && gbo >= 0)
          n.U(cv::Rect(gbo, ga, b.size, a.size)) += h;
        else if (ga >= 0)  // b is the board
          n.W[v](cv::Rect(0, ga, kPose, a.size)) += h;
        else if (gbo < 0)  // both the board
          n.V[v] += h;
        rb += b.size;
      }
      const cv::Mat ga_vec = L.g(cv::Rect(0, ra, 1, a.size));
      if (ga >= 0)
        n.gG(cv::Rect(0, ga, 1, a.size)) += ga_vec;
      else
        n.gb[v] += ga_vec;
      ra += a.size;
    }
  }
  return n;
}

// The reduced system over the devices, S = U - sum W V^-1 W^T, with Marquardt's damping, and
// (when asked) its right-hand side -gG + sum W V^-1 gb.
cv::Mat Bundle::schur(const Normal& n, double lambda, cv::Mat* rhs) const {
  cv::Mat S = n.U.clone();
  for (int i = 0; i < G_; ++i)
    S.at<double>(i, i) += held_[i] ? 1.0 : lambda * std::max(n.U.at<double>(i, i), 1e-9);
  if (rhs) *rhs = -n.gG;
  for (std::size_t v = 0; v < n.V.size(); ++v) {
    if (!view_used_[v]) continue;
    cv::Mat Vd = n.V[v].clone();
    for (int i = 0; i < kPose; ++i)
      Vd.at<double>(i, i) += lambda * std::max(n.V[v].at<double>(i, i), 1e-9);
    cv::Mat Vi;
    cv::invert(Vd, Vi, cv::DECOMP_CHOLESKY);
    const cv::Mat WVi = n.W[v] * Vi;
    S -= WVi * n.W[v].t();
    if (rhs) *rhs += WVi * n.gb[v];
  }
  return S;
}

std::expected<State, std::string> Bundle::step(const State& s, const Normal& n,
                                               double lambda) const {
  cv::Mat rhs;
  const cv::Mat S = schur(n, lambda, &rhs);
  cv::Mat dG;
  if (G_ > 0 && !cv::solve(S, rhs, dG, cv::DECOMP_CHOLESKY))
    if (!cv::solve(S, rhs, dG, cv::DECOMP_SVD))
      return std::unexpected("joint refinement: the reduced normal system is singular");
  State q = s;
  auto addGlobal = [&](Kind k, int i, int off, int size) {
    if (off < 0) return;
    double* p = blockData(q, k, i);
    for (int j = 0; j < size; ++j) p[j] += dG.at<double>(off + j);
  };
  for (int c = 0; c < static_cast<int>(pb_.cameras.size()); ++c) {
    addGlobal(Kind::kCamPose, c, cam_pose_off_[c], kPose);
    addGlobal(Kind::kCamIntr, c, cam_intr_off_[c], kIntr);
  }
  for (int p = 0; p < static_cast<int>(pb_.projectors.size()); ++p) {
    addGlobal(Kind::kProjPose, p, proj_pose_off_[p], kPose);
    addGlobal(Kind::kProjIntr, p, proj_intr_off_[p], kIntr);
  }
  for (std::size_t v = 0; v < n.V.size(); ++v) {
    if (!view_used_[v]) continue;
    cv::Mat Vd = n.V[v].clone();
    for (int i = 0; i < kPose; ++i)
      Vd.at<double>(i, i) += lambda * std::max(n.V[v].at<double>(i, i), 1e-9);
    cv::Mat rb = -n.gb[v];
    if (G_ > 0) rb -= n.W[v].t() * dG;
    cv::Mat db;
    cv::solve(Vd, rb, db, cv::DECOMP_CHOLESKY);
    for (int j = 0; j < kPose; ++j) q.board[v][j] += db.at<double>(j);
  }
  return q;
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
    double c0 = cost(s);
    if (!std::isfinite(c0)) return std::unexpected("joint refinement: the start reprojects to NaN");
    out.initial_cost = c0;
    double lambda = 1e-4;
    for (int it = 0; it < opt_.max_iterations; ++it) {
      const Normal n = normal(s);
      bool improved = false, converged = false;
      for (int tries = 0; tries < 12 && !improved; ++tries) {
        auto q = step(s, n, lambda);
        if (!q) return std::unexpected(q.error());
        const double c1 = cost(*q);
        if (std::isfinite(c1) && c1 < c0) {
          converged = (c0 - c1) < 1e-9 * c0;
          s = std::move(*q);
          c0 = c1;
          lambda = std::max(lambda / 10, 1e-12);
          improved = true;
        } else {
          lambda *= 10;
        }
      }
      ++out.iterations;
      if (!improved || converged) break;
    }
    out.final_cost = c0;
  }
  report(s, out);
  return out;
}

// Centre and orientation uncertainty of one pose block from its 6x6 covariance.
void poseSigma(const PoseVec& pv, const cv::Mat& cov, double& pos, double& depth, double& rot) {
  const Pose p0 = unpackPose(pv);
  cv::Mat Jc(3, kPose, CV_64F), Jr(3, kPose, CV_64F);
  for (int j = 0; j < kPose; ++j) {
    PoseVec q = pv;
    const double h = 1e-7 * (1.0 + std::abs(q[j]));
    q[j] += h;
    const Pose p1 = unpackPose(q);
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

void Bundle::report(const State& s, BundleResult& out) const {
  out.cameras = pb_.cameras;
  out.projectors = pb_.projectors;
  for (std::size_t c = 0; c < out.cameras.size(); ++c) {
    if (!out.cameras[c].present) continue;
    out.cameras[c].world_to_device = unpackPose(s.cam_pose[c]);
    out.cameras[c].model = unpackIntr(pb_.cameras[c].model, s.cam_intr[c]);
  }
  for (std::size_t p = 0; p < out.projectors.size(); ++p) {
    if (!out.projectors[p].present) continue;
    out.projectors[p].world_to_device = unpackPose(s.proj_pose[p]);
    out.projectors[p].model = unpackIntr(pb_.projectors[p].model, s.proj_intr[p]);
  }
  for (const auto& b : s.board) out.board_to_world.push_back(unpackPose(b));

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

  // Conditioning: the devices' covariance is the inverse of the reduced normal matrix (the
  // residuals are normalised by their noise), all data and the corners alone.
  const auto covOf = [&](bool corners_only) {
    const Normal n = normal(s, corners_only);
    const cv::Mat S = schur(n, 0, nullptr);
    // Corners alone leave the projectors unobserved: invert only the cameras' rows.
    std::vector<int> idx;
    for (int g = 0; g < G_; ++g)
      if (!held_[g] && S.at<double>(g, g) > 0) idx.push_back(g);
    cv::Mat sub(static_cast<int>(idx.size()), static_cast<int>(idx.size()), CV_64F);
    for (std::size_t a = 0; a < idx.size(); ++a)
      for (std::size_t b = 0; b < idx.size(); ++b)
        sub.at<double>(int(a), int(b)) = S.at<double>(idx[a], idx[b]);
    cv::Mat inv;
    cv::invert(sub, inv, cv::DECOMP_SVD);
    cv::Mat cov = cv::Mat::zeros(G_, G_, CV_64F);
    for (std::size_t a = 0; a < idx.size(); ++a)
      for (std::size_t b = 0; b < idx.size(); ++b)
        cov.at<double>(idx[a], idx[b]) = inv.at<double>(int(a), int(b));
    return cov;
  };
  const cv::Mat cov = covOf(false), cov_corners = covOf(true);
  auto sigmaOf = [&](const cv::Mat& C, int off, const PoseVec& pv, double& pos, double& depth,
                     double& rot) {
    if (off < 0) {
      pos = depth = rot = kNaN;
      return;
    }
    poseSigma(pv, C(cv::Rect(off, off, kPose, kPose)), pos, depth, rot);
  };
  for (std::size_t c = 0; c < pb_.cameras.size(); ++c) {
    auto& r = out.camera_reports[c];
    sigmaOf(cov, cam_pose_off_[c], s.cam_pose[c], r.sigma_position_mm, r.sigma_depth_mm,
            r.sigma_rotation_deg);
    double d = 0;
    sigmaOf(cov_corners, cam_pose_off_[c], s.cam_pose[c], r.sigma_position_corners_only_mm, d,
            r.sigma_rotation_corners_only_deg);
  }
  for (std::size_t p = 0; p < pb_.projectors.size(); ++p) {
    auto& r = out.projector_reports[p];
    sigmaOf(cov, proj_pose_off_[p], s.proj_pose[p], r.sigma_position_mm, r.sigma_depth_mm,
            r.sigma_rotation_deg);
    r.sigma_position_corners_only_mm = r.sigma_rotation_corners_only_deg = kNaN;
  }
}

}  // namespace

std::expected<BundleResult, std::string> refineUnitBundle(const BundleProblem& problem,
                                                          const BundleOptions& options) {
  Bundle b(problem, options);
  if (auto r = b.build(); !r) return std::unexpected(r.error());
  try {
    return b.solve();
  } catch (const cv::Exception& e) {
    return std::unexpected(std::string("joint refinement: OpenCV: ") + e.what());
  }
}

}  // namespace procam::vision
