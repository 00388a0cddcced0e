#include "vision/calib_joint.hpp"

#include <cmath>

#include "vision/calib_format.hpp"

namespace procam::vision {

namespace {

constexpr int kIntr = 9;  // fx fy cx cy k1 k2 p1 p2 k3
constexpr int kCam = 0, kProj = 9, kExtr = 18, kViews = 24;

void packDevice(const CameraModel& m, double* p) {
  p[0] = m.fx();
  p[1] = m.fy();
  p[2] = m.cx();
  p[3] = m.cy();
  for (int i = 0; i < 5; ++i) p[4 + i] = m.dist[i];
}

CameraModel unpackDevice(const double* p, cv::Size size) {
  CameraModel m;
  m.K = cv::Matx33d(p[0], 0, p[2], 0, p[1], p[3], 0, 0, 1);
  m.dist = {};
  for (int i = 0; i < 5; ++i) m.dist[i] = p[4 + i];
  m.dist_count = 5;
  m.size = size;
  return m;
}

void packPose(const Pose& pose, double* p) {
  const cv::Vec3d r = pose.rodrigues();
  for (int i = 0; i < 3; ++i) {
    p[i] = r[i];
    p[3 + i] = pose.T[i];
  }
}

Pose unpackPose(const double* p) {
  return Pose::fromRodrigues({p[0], p[1], p[2]}, {p[3], p[4], p[5]});
}

class Problem {
 public:
  explicit Problem(const JointProblem& jp) : jp_(jp) {
    const std::size_t V = jp.corners.size();
    n_ = kViews + 6 * static_cast<int>(V);
    std::size_t off = 0;
    for (std::size_t v = 0; v < V; ++v) {
      cam_off_.push_back(off);
      off += 2 * jp.corners[v].size();
      dense_off_.push_back(off);
      off += 2 * jp.dense[v].camera_px.size();
    }
    m_ = off;
  }
  int n() const { return n_; }
  std::size_t m() const { return m_; }

  std::vector<double> pack(const JointProblem& jp) const {
    std::vector<double> p(static_cast<std::size_t>(n_));
    packDevice(jp.camera, &p[kCam]);
    packDevice(jp.projector, &p[kProj]);
    packPose(jp.cam_to_proj, &p[kExtr]);
    for (std::size_t v = 0; v < jp.board_to_camera.size(); ++v)
      packPose(jp.board_to_camera[v], &p[kViews + 6 * v]);
    return p;
  }
  JointProblem unpack(const std::vector<double>& p) const {
    JointProblem out = jp_;
    out.camera = unpackDevice(&p[kCam], jp_.camera.size);
    out.projector = unpackDevice(&p[kProj], jp_.projector.size);
    out.cam_to_proj = unpackPose(&p[kExtr]);
    for (std::size_t v = 0; v < out.board_to_camera.size(); ++v)
      out.board_to_camera[v] = unpackPose(&p[kViews + 6 * v]);
    return out;
  }

  // Camera rays of every dense point (they depend on the camera parameters only).
  std::vector<std::vector<cv::Vec3d>> rays(const CameraModel& cam) const {
    std::vector<std::vector<cv::Vec3d>> r(jp_.dense.size());
    for (std::size_t v = 0; v < jp_.dense.size(); ++v) {
      r[v].reserve(jp_.dense[v].camera_px.size());
      for (const auto& px : jp_.dense[v].camera_px) r[v].push_back(cam.ray(px));
    }
    return r;
  }

  // Residuals of view v into res (at the fixed offsets). Returns false on a non-finite residual.
  bool evalView(const std::vector<double>& p, const std::vector<std::vector<cv::Vec3d>>& rays,
                std::size_t v, std::vector<double>& res) const {
    const CameraModel cam = unpackDevice(&p[kCam], jp_.camera.size);
    const CameraModel proj = unpackDevice(&p[kProj], jp_.projector.size);
    const Pose c2p = unpackPose(&p[kExtr]);
    const Pose b2c = unpackPose(&p[kViews + 6 * v]);
    bool ok = true;
    double* out = res.data() + cam_off_[v];
    const double wc = jp_.camera_weight, wp = jp_.projector_weight;
    for (std::size_t i = 0; i < jp_.corners[v].size(); ++i) {
      const cv::Point3f& o = jp_.corner_model[i];
      const cv::Point2d q = cam.project(b2c.apply({o.x, o.y, o.z}));
      out[2 * i] = wc * (q.x - jp_.corners[v][i].x);
      out[2 * i + 1] = wc * (q.y - jp_.corners[v][i].y);
    }
    const cv::Vec3d n(b2c.R(0, 2), b2c.R(1, 2), b2c.R(2, 2));
    const double nd = n.dot(b2c.T);
    out = res.data() + dense_off_[v];
    const auto& d = jp_.dense[v];
    for (std::size_t i = 0; i < d.camera_px.size(); ++i) {
      const cv::Vec3d& r = rays[v][i];
      const double t = nd / n.dot(r);
      const cv::Point2d q = proj.project(c2p.apply(t * r));
      out[2 * i] = wp * (q.x - d.projector_px[i].x);
      out[2 * i + 1] = wp * (q.y - d.projector_px[i].y);
    }
    for (std::size_t i = cam_off_[v]; i < dense_off_[v] + 2 * d.camera_px.size(); ++i)
      if (!std::isfinite(res[i])) ok = false;
    return ok;
  }

  bool evalAll(const std::vector<double>& p, const std::vector<std::vector<cv::Vec3d>>& rays,
               std::vector<double>& res) const {
    res.resize(m_);
    bool ok = true;
    for (std::size_t v = 0; v < jp_.corners.size(); ++v) ok = evalView(p, rays, v, res) && ok;
    return ok;
  }

  std::size_t viewBegin(std::size_t v) const { return cam_off_[v]; }
  std::size_t viewEnd(std::size_t v) const {
    return dense_off_[v] + 2 * jp_.dense[v].camera_px.size();
  }
  std::size_t denseBegin(std::size_t v) const { return dense_off_[v]; }

 private:
  const JointProblem& jp_;
  int n_ = 0;
  std::size_t m_ = 0;
  std::vector<std::size_t> cam_off_, dense_off_;
};

double sumSq(const std::vector<double>& r) {
  double s = 0;
  for (double x : r) s += x * x;
  return s;
}

}  // namespace

std::expected<JointSolution, std::string> refineJointly(const JointProblem& jp,
                                                        int max_iterations) {
  const std::size_t V = jp.corners.size();
  if (V == 0 || jp.dense.size() != V || jp.board_to_camera.size() != V)
    return std::unexpected("joint refinement: views, poses and dense points do not line up");
  Problem prob(jp);
  const int n = prob.n();
  const std::size_t m = prob.m();
  std::vector<double> p = prob.pack(jp);
  auto rays = prob.rays(prob.unpack(p).camera);
  std::vector<double> res;
  if (!prob.evalAll(p, rays, res))
    return std::unexpected("joint refinement: the initial estimate reprojects to NaN");
  double cost = sumSq(res);
  double lambda = 1e-3;
  int it = 0;
  bool converged = false;
  cv::Mat J(static_cast<int>(m), n, CV_64F);
  std::vector<double> r2(m);
  for (; it < max_iterations && !converged; ++it) {
    // Jacobian, column by column.
    J.setTo(0);
    for (int j = 0; j < n; ++j) {
      std::vector<double> q = p;
      const double h = 1e-7 * (1.0 + std::abs(p[j]));
      q[j] += h;
      std::size_t b = 0, e = m;
      bool ok;
      if (j < kProj) {  // camera intrinsics: rays move, every residual moves
        auto rq = prob.rays(prob.unpack(q).camera);
        ok = prob.evalAll(q, rq, r2);
      } else if (j < kViews) {  // projector or extrinsic: dense residuals only
        ok = prob.evalAll(q, rays, r2);
      } else {  // one board pose: its view only
        const std::size_t v = static_cast<std::size_t>(j - kViews) / 6;
        r2 = res;
        ok = prob.evalView(q, rays, v, r2);
        b = prob.viewBegin(v);
        e = prob.viewEnd(v);
      }
      if (!ok) continue;  // a non-finite step leaves the column at zero (parameter held)
      for (std::size_t i = b; i < e; ++i)
        J.at<double>(static_cast<int>(i), j) = (r2[i] - res[i]) / h;
    }
    cv::Mat A, g;
    cv::mulTransposed(J, A, true);  // J^T J
    const cv::Mat rv(static_cast<int>(m), 1, CV_64F, res.data());
    cv::gemm(J, rv, 1, cv::noArray(), 0, g, cv::GEMM_1_T);  // J^T r without a transposed copy
    bool improved = false;
    for (int tries = 0; tries < 10 && !improved; ++tries) {
      cv::Mat Al = A.clone();
      for (int k = 0; k < n; ++k)
        Al.at<double>(k, k) += lambda * std::max(A.at<double>(k, k), 1e-12);
      cv::Mat delta;
      if (!cv::solve(Al, -g, delta, cv::DECOMP_CHOLESKY)) cv::solve(Al, -g, delta, cv::DECOMP_SVD);
      std::vector<double> q = p;
      for (int k = 0; k < n; ++k) q[static_cast<std::size_t>(k)] += delta.at<double>(k);
      auto rq = prob.rays(prob.unpack(q).camera);
      if (prob.evalAll(q, rq, r2)) {
        const double c2 = sumSq(r2);
        if (c2 < cost) {
          const double gain = (cost - c2) / cost;
          p = q;
          rays = std::move(rq);
          res = r2;
          cost = c2;
          lambda = std::max(lambda / 10, 1e-12);
          improved = true;
          converged = gain < 1e-7;  // the cost no longer moves
          break;
        }
      }
      lambda *= 10;
    }
    if (!improved) break;  // no step lowers the cost: at a minimum
  }
  JointSolution out;
  out.refined = prob.unpack(p);
  out.iterations = it;
  if (auto r = out.refined.camera.validate("jointly refined camera"); !r)
    return std::unexpected(r.error());
  if (auto r = out.refined.projector.validate("jointly refined projector"); !r)
    return std::unexpected(r.error());
  double sc = 0, sp = 0;
  std::size_t nc = 0, np = 0;
  for (std::size_t v = 0; v < V; ++v) {
    double a = 0, b = 0;
    for (std::size_t i = prob.viewBegin(v); i < prob.denseBegin(v); ++i) a += res[i] * res[i];
    for (std::size_t i = prob.denseBegin(v); i < prob.viewEnd(v); ++i) b += res[i] * res[i];
    a /= jp.camera_weight * jp.camera_weight;
    b /= jp.projector_weight * jp.projector_weight;
    const std::size_t ncv = jp.corners[v].size(), npv = jp.dense[v].camera_px.size();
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
