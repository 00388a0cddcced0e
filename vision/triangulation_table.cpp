#include "vision/triangulation_table.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include <opencv2/core/hal/intrin.hpp>

#include "vision/calib_format.hpp"
#include "vision/triangulation_kernel.hpp"

namespace procam::vision {

namespace {

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
// Single-axis Newton steps on the depth: at most this many, stopping after a step below
// kSingleAxisConverged of the depth. Newton converges quadratically: after a step s the error is
// about s^2 f'' / (2 f'), with f'' / f' of the order of 1 / depth for a lens (the projected
// coordinate bends over the depth, not over millimetres), so a step of 1e-5 of the depth (0.05 mm
// at 5 m) leaves ~1e-10 of it (0.5 nm), under the float the point is stored in (6e-8); the
// table-vs-exact figures (0.0003 mm, the float rounding) are the same as with a 1e-7 stop, one
// step fewer for most pixels.
constexpr int kSingleAxisSteps = 50;
// Pixels whose single-axis steps run side by side, and the steps they all take together.
constexpr std::size_t kPlaneLanes = 8;
constexpr int kSingleAxisLaneSteps = 2;
constexpr double kSingleAxisConverged = 1e-5;
// Largest interpolation error of the projector grid, in normalised units: at 5 m with a 75 mm
// baseline, 1e-8 is 3 um of depth (the table's budget is 10 um); a few times float's rounding of
// the displacement c.
constexpr double kGridTolerance = 1e-8;

}  // namespace

std::expected<TriangulationTable, std::string> TriangulationTable::build(
    const ProCamRig& rig, TriangulationKernel kernel) {
  if (auto r = rig.validate(); !r) return std::unexpected("triangulation table: " + r.error());
  auto chosen = resolveTriangulationKernel(kernel);
  if (!chosen) return std::unexpected(chosen.error());
  if (rig.camera.size.width < 1 || rig.camera.size.height < 1)
    return std::unexpected("triangulation table: camera image size is unknown (0x0)");
  if (rig.projector.size.width < 2 || rig.projector.size.height < 2)
    return std::unexpected(detail::format(
        "triangulation table: projector size {}x{} is unknown or too small; give it (--proj WxH)",
        rig.projector.size.width, rig.projector.size.height));
  TriangulationTable t;
  t.kernel_ = *chosen;
  t.cam_size_ = rig.camera.size;
  t.proj_size_ = rig.projector.size;
  t.projector_ = rig.projector;
  t.cfx_ = rig.camera.fx();
  t.cfy_ = rig.camera.fy();
  t.ccx_ = rig.camera.cx();
  t.ccy_ = rig.camera.cy();
  t.R_ = rig.cam_to_proj.R;
  t.T_ = rig.cam_to_proj.T;
  t.pfx_ = rig.projector.fx();
  t.pfy_ = rig.projector.fy();
  t.pcx_ = rig.projector.cx();
  t.pcy_ = rig.projector.cy();
  const std::size_t n = static_cast<std::size_t>(t.cam_size_.area());
  t.cdx_.resize(n);
  t.cdy_.resize(n);
  const int W = t.cam_size_.width;
  std::atomic<bool> ok{true};
  cv::parallel_for_(cv::Range(0, t.cam_size_.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y)
      for (int x = 0; x < W; ++x) {
        const std::size_t i = static_cast<std::size_t>(y) * W + x;
        const cv::Point2d q = rig.camera.pixelToNormalized({double(x), double(y)});
        if (!std::isfinite(q.x)) ok = false;
        t.cdx_[i] = static_cast<float>(q.x - (x - t.ccx_) / t.cfx_);
        t.cdy_[i] = static_cast<float>(q.y - (y - t.ccy_) / t.cfy_);
      }
  });
  t.proj_distorted_ = rig.projector.hasDistortion();
  if (t.proj_distorted_ && !t.buildProjectorGrid(rig.projector)) ok = false;
  if (!ok)
    return std::unexpected(
        "triangulation table: a lens model does not invert over its whole image (distortion "
        "folds over); check the calibration");
  return t;
}

void TriangulationTable::cameraRay(std::size_t i, double& rx, double& ry) const {
  const std::size_t W = static_cast<std::size_t>(cam_size_.width);
  rx = (double(i % W) - ccx_) / cfx_ + cdx_[i];
  ry = (double(i / W) - ccy_) / cfy_ + cdy_[i];
}

namespace {

// The lens's displacement c(l) = distort(l) - l at a linear normalised point, in float, with
// OpenCV's model written as x ((1 + N) / (1 + M) - 1) = x (N - M) / (1 + M). The vector loop in
// projectorPoints() repeats it operation for operation, so both give the same bits.
struct Displacement {
  float a1, a2, a3, k4, k5, k6, tp1, tp2, p1, p2;  // a = k1..k3 minus k4..k6; tp = 2 p
  explicit Displacement(const CameraModel& m)
      : a1(float(m.dist[0] - m.dist[5])),
        a2(float(m.dist[1] - m.dist[6])),
        a3(float(m.dist[4] - m.dist[7])),
        k4(float(m.dist[5])),
        k5(float(m.dist[6])),
        k6(float(m.dist[7])),
        tp1(float(2 * m.dist[2])),
        tp2(float(2 * m.dist[3])),
        p1(float(m.dist[2])),
        p2(float(m.dist[3])) {}
  void operator()(float x, float y, float& cx, float& cy) const {
    const float r2 = x * x + y * y;
    const float rad = r2 * (a1 + r2 * (a2 + r2 * a3)) / (1.0f + r2 * (k4 + r2 * (k5 + r2 * k6)));
    cx = x * rad + (tp1 * x * y + p2 * (r2 + 2.0f * x * x));
    cy = y * rad + (p1 * (r2 + 2.0f * y * y) + tp2 * x * y);
  }
};

// One coordinate of OpenCV's lens model (k1..k6, p1, p2) at an undistorted normalised point, and
// its gradient: what a single-axis Newton step needs (camera_model.cpp's distortWithJacobian,
// one row of it).
struct LensRow {
  double k1, k2, k3, k4, k5, k6, p1, p2;
  bool cols, rational;
  explicit LensRow(const CameraModel& m, bool columns)
      : k1(m.dist[0]),
        k2(m.dist[1]),
        k3(m.dist[4]),
        k4(m.dist[5]),
        k5(m.dist[6]),
        k6(m.dist[7]),
        p1(m.dist[2]),
        p2(m.dist[3]),
        cols(columns),
        rational(m.dist[5] != 0 || m.dist[6] != 0 || m.dist[7] != 0) {}
  // d = the distorted coordinate, (gx, gy) its derivatives by x and y. Divisions are the cost of
  // a step; without k4..k6 the model's denominator is 1 and there is none.
  void operator()(double x, double y, double& d, double& gx, double& gy) const {
    const double r2 = x * x + y * y;
    const double num = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dnum = k1 + r2 * (2 * k2 + 3 * k3 * r2);
    double kr = num, dkr = dnum;  // kr and d kr / d r2
    if (rational) {
      const double den = 1 + r2 * (k4 + r2 * (k5 + r2 * k6));
      const double dden = k4 + r2 * (2 * k5 + 3 * k6 * r2);
      const double iden = 1.0 / den;
      kr = num * iden;
      dkr = (dnum - kr * dden) * iden;
    }
    if (cols) {
      d = x * kr + 2 * p1 * x * y + p2 * (r2 + 2 * x * x);
      gx = kr + 2 * x * x * dkr + 2 * p1 * y + 6 * p2 * x;
      gy = 2 * x * y * dkr + 2 * p1 * x + 2 * p2 * y;
    } else {
      d = y * kr + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y;
      gx = 2 * x * y * dkr + 2 * p1 * x + 2 * p2 * y;
      gy = kr + 2 * y * y * dkr + 6 * p1 * y + 2 * p2 * x;
    }
  }
};

}  // namespace

detail::TriangulationKernelParams TriangulationTable::kernelParams() const {
  detail::TriangulationKernelParams p{};
  p.ccx = ccx_;
  p.ccy = ccy_;
  p.ifx = 1.0 / cfx_;
  p.ify = 1.0 / cfy_;
  p.cdx = cdx_.data();
  p.cdy = cdy_.data();
  p.width = cam_size_.width;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.R[3 * r + c] = R_(r, c);
    p.T[r] = T_[r];
  }
  p.maxx = float(proj_size_.width - 1);
  p.maxy = float(proj_size_.height - 1);
  p.pcx = pcx_;
  p.pcy = pcy_;
  p.ipfx = 1.0 / pfx_;
  p.ipfy = 1.0 / pfy_;
  p.distorted = proj_distorted_;
  const Displacement disp(projector_);
  p.a1 = disp.a1;
  p.a2 = disp.a2;
  p.a3 = disp.a3;
  p.k4 = disp.k4;
  p.k5 = disp.k5;
  p.k6 = disp.k6;
  p.tp1 = disp.tp1;
  p.tp2 = disp.tp2;
  p.p1 = disp.p1;
  p.p2 = disp.p2;
  p.grid = proj_distorted_ ? &proj_grid_[0][0] : nullptr;
  p.grid_nx = grid_nx_;
  p.grid_ny = grid_ny_;
  p.grid_ux = grid_ux_;
  p.grid_uy = grid_uy_;
  return p;
}

bool TriangulationTable::buildProjectorGrid(const CameraModel& m) {
  // q = l - c(l) + e(p): one fixed-point step of the inverse from the linear point l, plus the
  // residual e = exact - (l - c(l)), which is second order in the distortion (about c' c), so
  // smooth enough for bilinear interpolation over a coarse grid. The grid is the coarsest (down
  // from 32 pixels) whose interpolation error, checked at every cell's centre and edge
  // midpoints, is under kGridTolerance.
  const Displacement disp(m);
  const double W = proj_size_.width - 1, H = proj_size_.height - 1;
  auto residual = [&](double px, double py, cv::Vec2d& e) {
    const cv::Point2d exact = m.pixelToNormalized({px, py});
    const double lx = (px - pcx_) / pfx_, ly = (py - pcy_) / pfy_;
    float cx, cy;
    disp(float(lx), float(ly), cx, cy);
    e = cv::Vec2d(exact.x - (lx - double(cx)), exact.y - (ly - double(cy)));
    return std::isfinite(exact.x);
  };
  for (int cell = 32;; cell /= 2) {
    grid_nx_ = std::max(1, static_cast<int>(std::ceil(W / cell)));
    grid_ny_ = std::max(1, static_cast<int>(std::ceil(H / cell)));
    const double sx = W / grid_nx_, sy = H / grid_ny_;  // pixels a cell
    grid_ux_ = static_cast<float>(grid_nx_ / W);
    grid_uy_ = static_cast<float>(grid_ny_ / H);
    const int NX = grid_nx_ + 1;
    proj_grid_.assign(static_cast<std::size_t>(NX) * (grid_ny_ + 1), cv::Vec2f(0, 0));
    std::atomic<bool> ok{true};
    cv::parallel_for_(cv::Range(0, grid_ny_ + 1), [&](const cv::Range& rows) {
      for (int j = rows.start; j < rows.end; ++j)
        for (int i = 0; i < NX; ++i) {
          cv::Vec2d e;
          if (!residual(std::min(i * sx, W), std::min(j * sy, H), e)) ok = false;
          proj_grid_[static_cast<std::size_t>(j) * NX + i] = cv::Vec2f(e);
        }
    });
    if (!ok) return false;
    std::atomic<bool> fine{true};
    cv::parallel_for_(cv::Range(0, grid_ny_), [&](const cv::Range& rows) {
      for (int j = rows.start; j < rows.end && fine; ++j)
        for (int i = 0; i < grid_nx_; ++i)
          for (const auto& f : {cv::Vec2d(0.5, 0.5), cv::Vec2d(0.5, 0), cv::Vec2d(0, 0.5)}) {
            const double px = (i + f[0]) * sx, py = (j + f[1]) * sy;
            const cv::Point2d exact = m.pixelToNormalized({px, py});
            double qx, qy;
            if (!std::isfinite(exact.x) || !undistortProjector(px, py, qx, qy)) continue;
            if (std::abs(qx - exact.x) > kGridTolerance || std::abs(qy - exact.y) > kGridTolerance)
              fine = false;
          }
    });
    if (fine || cell == 1) return true;
  }
}

bool TriangulationTable::undistortProjector(double px, double py, double& xn, double& yn) const {
  // Written so that NaN fails the test.
  if (!(px >= 0 && py >= 0 && px <= double(proj_size_.width - 1) &&
        py <= double(proj_size_.height - 1)))
    return false;
  xn = (px - pcx_) / pfx_;
  yn = (py - pcy_) / pfy_;
  if (!proj_distorted_) return true;
  float cx, cy;
  Displacement{projector_}(float(xn), float(yn), cx, cy);
  const double u = px * grid_ux_, v = py * grid_uy_;
  const int i = std::min(static_cast<int>(u), grid_nx_ - 1);
  const int j = std::min(static_cast<int>(v), grid_ny_ - 1);
  const double fu = u - i, fv = v - j;
  const int NX = grid_nx_ + 1;
  const cv::Vec2f* g = proj_grid_.data() + static_cast<std::size_t>(j) * NX + i;
  const cv::Vec2d top = cv::Vec2d(g[0]) + (cv::Vec2d(g[1]) - cv::Vec2d(g[0])) * fu;
  const cv::Vec2d bot = cv::Vec2d(g[NX]) + (cv::Vec2d(g[NX + 1]) - cv::Vec2d(g[NX])) * fu;
  const cv::Vec2d e = top + (bot - top) * fv;
  xn += e[0] - double(cx);
  yn += e[1] - double(cy);
  return true;
}

namespace {

// Ray-ray for one pixel from its camera ray r = (rx, ry, 1) and undistorted projector point
// q = (qx, qy, 1): a = R r, u = a x q, v = q x T, t = (v . u) / (u . u). The two dot products
// are where the precision goes (u is a small cross product of near-parallel rays), so they are
// double; their quotient and everything after it only need float's relative precision (6e-8:
// 0.3 um at 5 m), so the division and the outputs are float. The scalar form of the vector loops
// below, operation for operation (tails, and targets without 64-bit float SIMD).
struct RayRay {
  cv::Matx33d R;
  double Tx, Ty, Tz;
  void operator()(double rx, double ry, double qx, double qy, cv::Vec3f& out, float* gap) const {
    const double ax = R(0, 0) * rx + R(0, 1) * ry + R(0, 2);
    const double ay = R(1, 0) * rx + R(1, 1) * ry + R(1, 2);
    const double az = R(2, 0) * rx + R(2, 1) * ry + R(2, 2);
    const double ux = ay - az * qy, uy = az * qx - ax, uz = ax * qy - ay * qx;
    const double vx = qy * Tz - Ty, vy = Tx - qx * Tz, vz = qx * Ty - qy * Tx;
    const double uu = ux * ux + uy * uy + uz * uz;
    const double vu = vx * ux + vy * uy + vz * uz;
    float t = static_cast<float>(vu) / static_cast<float>(uu);
    // In front of both devices (NaN fails the test).
    if (!(t > 0 && t * static_cast<float>(az) + static_cast<float>(Tz) > 0)) t = kNaNf;
    out = cv::Vec3f(t * static_cast<float>(rx), t * static_cast<float>(ry), t);
    if (gap)
      *gap = std::isnan(t) ? kNaNf
                           : std::abs(static_cast<float>(Tx * ux + Ty * uy + Tz * uz)) /
                                 std::sqrt(static_cast<float>(uu));
  }
};

#if CV_SIMD128_64F
// The same in two double lanes (SSE2, NEON on AArch64) up to the dot products, then four float
// lanes. Four pixels a call, so the outputs are whole float vectors.
struct RayRayVec {
  cv::v_float64x2 R00, R01, R02, R10, R11, R12, R20, R21, R22, Tx, Ty, Tz;
  cv::v_float32x4 fTz, fzero, fnan;
  explicit RayRayVec(const cv::Matx33d& R, const cv::Vec3d& T)
      : R00(cv::v_setall_f64(R(0, 0))),
        R01(cv::v_setall_f64(R(0, 1))),
        R02(cv::v_setall_f64(R(0, 2))),
        R10(cv::v_setall_f64(R(1, 0))),
        R11(cv::v_setall_f64(R(1, 1))),
        R12(cv::v_setall_f64(R(1, 2))),
        R20(cv::v_setall_f64(R(2, 0))),
        R21(cv::v_setall_f64(R(2, 1))),
        R22(cv::v_setall_f64(R(2, 2))),
        Tx(cv::v_setall_f64(T[0])),
        Ty(cv::v_setall_f64(T[1])),
        Tz(cv::v_setall_f64(T[2])),
        fTz(cv::v_setall_f32(static_cast<float>(T[2]))),
        fzero(cv::v_setzero_f32()),
        fnan(cv::v_setall_f32(kNaNf)) {}

  struct Two {
    cv::v_float64x2 az, vu, uu, tu;
  };
  template <bool kGap>
  Two two(cv::v_float64x2 rx, cv::v_float64x2 ry, cv::v_float64x2 qx, cv::v_float64x2 qy) const {
    const cv::v_float64x2 ax = R00 * rx + R01 * ry + R02;
    const cv::v_float64x2 ay = R10 * rx + R11 * ry + R12;
    const cv::v_float64x2 az = R20 * rx + R21 * ry + R22;
    const cv::v_float64x2 ux = ay - az * qy, uy = az * qx - ax, uz = ax * qy - ay * qx;
    const cv::v_float64x2 vx = qy * Tz - Ty, vy = Tx - qx * Tz, vz = qx * Ty - qy * Tx;
    Two o{az, vx * ux + vy * uy + vz * uz, ux * ux + uy * uy + uz * uz, {}};
    if (kGap) o.tu = Tx * ux + Ty * uy + Tz * uz;
    return o;
  }
  // Four pixels: rays (rx0, ry0) for the first two, (rx1, ry1) for the last two; q from qx/qy.
  template <bool kGap>
  void four(cv::v_float64x2 rx0, cv::v_float64x2 ry0, cv::v_float64x2 rx1, cv::v_float64x2 ry1,
            const double* qx, const double* qy, cv::Vec3f* out, float* gap) const {
    const Two a = two<kGap>(rx0, ry0, cv::v_load(qx), cv::v_load(qy));
    const Two b = two<kGap>(rx1, ry1, cv::v_load(qx + 2), cv::v_load(qy + 2));
    const cv::v_float32x4 uu = cv::v_cvt_f32(a.uu, b.uu);
    cv::v_float32x4 t = cv::v_cvt_f32(a.vu, b.vu) / uu;
    t = cv::v_select((t > fzero) & (t * cv::v_cvt_f32(a.az, b.az) + fTz > fzero), t, fnan);
    cv::v_store_interleave(&out[0][0], t * cv::v_cvt_f32(rx0, rx1), t * cv::v_cvt_f32(ry0, ry1), t);
    if (kGap) {
      // The gap is a quality figure: float is plenty.
      const cv::v_float32x4 g = cv::v_abs(cv::v_cvt_f32(a.tu, b.tu)) / cv::v_sqrt(uu);
      cv::v_store(gap, cv::v_select(t == t, g, fnan));
    }
  }
  void four(cv::v_float64x2 rx0, cv::v_float64x2 ry0, cv::v_float64x2 rx1, cv::v_float64x2 ry1,
            const double* qx, const double* qy, cv::Vec3f* out, float* gap) const {
    if (gap)
      four<true>(rx0, ry0, rx1, ry1, qx, qy, out, gap);
    else
      four<false>(rx0, ry0, rx1, ry1, qx, qy, out, gap);
  }
};
#endif

}  // namespace

void TriangulationTable::projectorPoints(std::size_t n, const float* col, const float* row,
                                         double* qxs, double* qys) const {
  // q = l - c(l) + e(p) (see buildProjectorGrid): the displacement c and the bilinear residual e
  // in float, in the same order in both loops, added to the linear part l in double, so a pixel
  // gets the same bits whichever loop computes it (full and sparse updates must agree). The
  // correction is below 0.1, so float's rounding of it is ~1e-9. Invalid pixels get a NaN
  // correction, which makes q NaN.
  const float maxx = float(proj_size_.width - 1), maxy = float(proj_size_.height - 1);
  const double ipfx = 1.0 / pfx_, ipfy = 1.0 / pfy_;
  const float fpcx = float(pcx_), fpcy = float(pcy_), fipfx = float(ipfx), fipfy = float(ipfy);
  const Displacement disp(projector_);
  const bool distorted = proj_distorted_;
  const float* grid = distorted ? &proj_grid_[0][0] : nullptr;
  const int NX = grid_nx_ + 1;
  std::size_t k = 0;
#if CV_SIMD128_64F
  {
    // Four pixels an iteration. The grid is small enough to stay in cache (a few hundred KB at
    // most); the four nodes a pixel needs are two pairs of adjacent (ex, ey) entries, one 16-byte
    // load each, and a 4x4 transpose of four pixels' loads gives them as vectors, so all of the
    // interpolation is vector arithmetic (x86-64's baseline, SSE2, has no gather).
    using cv::v_float32x4;
    using cv::v_float64x2;
    using cv::v_int32x4;
    const v_float32x4 fzero = cv::v_setzero_f32(), fnan = cv::v_setall_f32(kNaNf);
    const v_float32x4 one = cv::v_setall_f32(1.0f), two = cv::v_setall_f32(2.0f);
    const v_float32x4 vmaxx = cv::v_setall_f32(maxx), vmaxy = cv::v_setall_f32(maxy);
    const v_float32x4 vfpcx = cv::v_setall_f32(fpcx), vfpcy = cv::v_setall_f32(fpcy);
    const v_float32x4 vfipfx = cv::v_setall_f32(fipfx), vfipfy = cv::v_setall_f32(fipfy);
    const v_float32x4 a1 = cv::v_setall_f32(disp.a1), a2 = cv::v_setall_f32(disp.a2),
                      a3 = cv::v_setall_f32(disp.a3), k4 = cv::v_setall_f32(disp.k4),
                      k5 = cv::v_setall_f32(disp.k5), k6 = cv::v_setall_f32(disp.k6),
                      tp1 = cv::v_setall_f32(disp.tp1), tp2 = cv::v_setall_f32(disp.tp2),
                      p1 = cv::v_setall_f32(disp.p1), p2 = cv::v_setall_f32(disp.p2);
    const v_float32x4 ux = cv::v_setall_f32(grid_ux_), uy = cv::v_setall_f32(grid_uy_);
    const v_int32x4 ilast = cv::v_setall_s32(grid_nx_ - 1), jlast = cv::v_setall_s32(grid_ny_ - 1);
    const v_float64x2 pcx = cv::v_setall_f64(pcx_), pcy = cv::v_setall_f64(pcy_);
    const v_float64x2 vipfx = cv::v_setall_f64(ipfx), vipfy = cv::v_setall_f64(ipfy);
    const std::size_t row_stride = 2 * static_cast<std::size_t>(NX);
    alignas(16) int ii[4], jj[4];
    for (; k + 4 <= n; k += 4) {
      v_float32x4 px = cv::v_load(col + k), py = cv::v_load(row + k);
      // NaN fails every comparison, so NaN inputs are invalid too.
      const v_float32x4 ok = (px >= fzero) & (py >= fzero) & (px <= vmaxx) & (py <= vmaxy);
      px = cv::v_select(ok, px, fzero);  // keeps the grid loads inside the grid
      py = cv::v_select(ok, py, fzero);
      v_float32x4 dx = fzero, dy = fzero;
      if (distorted) {
        const v_float32x4 x = (px - vfpcx) * vfipfx, y = (py - vfpcy) * vfipfy;
        const v_float32x4 r2 = x * x + y * y;
        const v_float32x4 rad =
            r2 * (a1 + r2 * (a2 + r2 * a3)) / (one + r2 * (k4 + r2 * (k5 + r2 * k6)));
        const v_float32x4 cx = x * rad + (tp1 * x * y + p2 * (r2 + two * x * x));
        const v_float32x4 cy = y * rad + (p1 * (r2 + two * y * y) + tp2 * x * y);
        const v_float32x4 u = px * ux, v = py * uy;
        const v_int32x4 i = cv::v_min(cv::v_trunc(u), ilast);
        const v_int32x4 j = cv::v_min(cv::v_trunc(v), jlast);
        const v_float32x4 fu = u - cv::v_cvt_f32(i), fv = v - cv::v_cvt_f32(j);
        cv::v_store_aligned(ii, i);
        cv::v_store_aligned(jj, j);
        v_float32x4 top[4], bot[4];
        for (int m = 0; m < 4; ++m) {
          const float* g = grid + 2 * (static_cast<std::size_t>(jj[m]) * NX + ii[m]);
          top[m] = cv::v_load(g);  // ex, ey at node (i, j), then at (i + 1, j)
          bot[m] = cv::v_load(g + row_stride);
        }
        v_float32x4 tx0, ty0, tx1, ty1, bx0, by0, bx1, by1;
        cv::v_transpose4x4(top[0], top[1], top[2], top[3], tx0, ty0, tx1, ty1);
        cv::v_transpose4x4(bot[0], bot[1], bot[2], bot[3], bx0, by0, bx1, by1);
        const v_float32x4 tx = tx0 + (tx1 - tx0) * fu, ty = ty0 + (ty1 - ty0) * fu;
        const v_float32x4 bx = bx0 + (bx1 - bx0) * fu, by = by0 + (by1 - by0) * fu;
        dx = (tx + (bx - tx) * fv) - cx;
        dy = (ty + (by - ty) * fv) - cy;
      }
      dx = cv::v_select(ok, dx, fnan);
      dy = cv::v_select(ok, dy, fnan);
      cv::v_store(qxs + k, (cv::v_cvt_f64(px) - pcx) * vipfx + cv::v_cvt_f64(dx));
      cv::v_store(qxs + k + 2, (cv::v_cvt_f64_high(px) - pcx) * vipfx + cv::v_cvt_f64_high(dx));
      cv::v_store(qys + k, (cv::v_cvt_f64(py) - pcy) * vipfy + cv::v_cvt_f64(dy));
      cv::v_store(qys + k + 2, (cv::v_cvt_f64_high(py) - pcy) * vipfy + cv::v_cvt_f64_high(dy));
    }
  }
#endif
  for (; k < n; ++k) {
    float px = col[k], py = row[k];
    const bool ok = px >= 0 && py >= 0 && px <= maxx && py <= maxy;  // NaN fails too
    if (!ok) px = py = 0;
    float dx = 0, dy = 0;
    if (distorted) {
      float cx, cy;
      disp((px - fpcx) * fipfx, (py - fpcy) * fipfy, cx, cy);
      const float u = px * grid_ux_, v = py * grid_uy_;
      const int i = std::min(static_cast<int>(u), grid_nx_ - 1);
      const int j = std::min(static_cast<int>(v), grid_ny_ - 1);
      const float fu = u - float(i), fv = v - float(j);
      const float* g = grid + 2 * (static_cast<std::size_t>(j) * NX + i);
      const float* b = g + 2 * NX;
      const float tx = g[0] + (g[2] - g[0]) * fu, ty = g[1] + (g[3] - g[1]) * fu;
      const float bx = b[0] + (b[2] - b[0]) * fu, by = b[1] + (b[3] - b[1]) * fu;
      dx = (tx + (bx - tx) * fv) - cx;
      dy = (ty + (by - ty) * fv) - cy;
    }
    if (!ok) dx = dy = kNaNf;
    qxs[k] = (double(px) - pcx_) * ipfx + double(dx);
    qys[k] = (double(py) - pcy_) * ipfy + double(dy);
  }
}

void TriangulationTable::runBoth(std::size_t first, std::size_t n, const float* col,
                                 const float* row, cv::Vec3f* out, float* gap, double* q) const {
  // Pass 1: projector undistortion into q, as two planes qx = q[k], qy = q[n + k].
  double* qxs = q;
  double* qys = q + n;
  projectorPoints(n, col, row, qxs, qys);
  // Pass 2: the arithmetic, one image row segment at a time so the camera pixel's x advances
  // without a test (a division per pixel would cost more than the rest).
  const RayRay one{R_, T_[0], T_[1], T_[2]};
  const std::size_t W = static_cast<std::size_t>(cam_size_.width);
  const double inv_fx = 1.0 / cfx_;
  const float* cdx = cdx_.data() + first;
  const float* cdy = cdy_.data() + first;
#if CV_SIMD128_64F
  const RayRayVec vec(R_, T_);
  const cv::v_float64x2 ccx = cv::v_setall_f64(ccx_), ifx = cv::v_setall_f64(inv_fx);
#endif
  for (std::size_t k0 = 0; k0 < n;) {
    const std::size_t x0 = (first + k0) % W, y = (first + k0) / W;
    const std::size_t k1 = std::min(n, k0 + (W - x0));
    const double lin_y = (double(y) - ccy_) / cfy_;
    std::size_t k = k0;
#if CV_SIMD128_64F
    const cv::v_float64x2 ly = cv::v_setall_f64(lin_y);
    for (double xs = double(x0); k + 4 <= k1; k += 4, xs += 4) {
      const cv::v_float64x2 rx0 =
          (cv::v_float64x2(xs, xs + 1) - ccx) * ifx + cv::v_cvt_f64(cv::v_load_low(cdx + k));
      const cv::v_float64x2 rx1 = (cv::v_float64x2(xs + 2, xs + 3) - ccx) * ifx +
                                  cv::v_cvt_f64(cv::v_load_low(cdx + k + 2));
      const cv::v_float64x2 ry0 = ly + cv::v_cvt_f64(cv::v_load_low(cdy + k));
      const cv::v_float64x2 ry1 = ly + cv::v_cvt_f64(cv::v_load_low(cdy + k + 2));
      vec.four(rx0, ry0, rx1, ry1, qxs + k, qys + k, out + k, gap ? gap + k : nullptr);
    }
#endif
    for (; k < k1; ++k) {
      const double rx = (double(x0 + (k - k0)) - ccx_) * inv_fx + cdx[k];
      one(rx, lin_y + cdy[k], qxs[k], qys[k], out[k], gap ? gap + k : nullptr);
    }
    k0 = k1;
  }
}

void TriangulationTable::runBothListed(std::span<const std::int32_t> pixels, const float* col,
                                       const float* row, cv::Vec3f* out, float* gap) const {
  // The listed pixels are packed into short contiguous batches (their projector coordinates and
  // camera rays, computed exactly as runBoth() computes them), run through the same kernels, and
  // the results scattered back. Listed in image order, the packing reads every table in order.
  constexpr std::size_t kBatch = 256;
  alignas(16) float pc[kBatch], pr[kBatch], gb[kBatch];
  alignas(16) double q[2 * kBatch], rx[kBatch], ry[kBatch];
  alignas(16) cv::Vec3f ob[kBatch];
  const RayRay one{R_, T_[0], T_[1], T_[2]};
  const std::size_t W = static_cast<std::size_t>(cam_size_.width);
  const double inv_fx = 1.0 / cfx_;
#if CV_SIMD128_64F
  const RayRayVec vec(R_, T_);
#endif
  for (std::size_t b0 = 0; b0 < pixels.size(); b0 += kBatch) {
    const std::size_t n = std::min(kBatch, pixels.size() - b0);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = static_cast<std::size_t>(pixels[b0 + k]);
      pc[k] = col[i];
      pr[k] = row[i];
      rx[k] = (double(i % W) - ccx_) * inv_fx + double(cdx_[i]);
      ry[k] = (double(i / W) - ccy_) / cfy_ + double(cdy_[i]);
    }
    projectorPoints(n, pc, pr, q, q + n);
    float* g = gap ? gb : nullptr;
    std::size_t k = 0;
#if CV_SIMD128_64F
    for (; k + 4 <= n; k += 4)
      vec.four(cv::v_load(rx + k), cv::v_load(ry + k), cv::v_load(rx + k + 2),
               cv::v_load(ry + k + 2), q + k, q + n + k, ob + k, g ? g + k : nullptr);
#endif
    for (; k < n; ++k) one(rx[k], ry[k], q[k], q[n + k], ob[k], g ? g + k : nullptr);
    for (k = 0; k < n; ++k) {
      const std::size_t i = static_cast<std::size_t>(pixels[b0 + k]);
      out[i] = ob[k];
      if (gap) gap[i] = gb[k];
    }
  }
}

cv::Vec3f TriangulationTable::pixel(std::size_t i, float c_col, float c_row, TriangulationAxis axis,
                                    float* gap) const {
  if (axis == TriangulationAxis::kBoth) {
    double q[2];
    cv::Vec3f out;
    float g = kNaNf;
#if PROCAM_TRIANGULATION_AVX2
    if (kernel_ == TriangulationKernel::kAvx2)
      detail::rayRayRunAvx2(kernelParams(), i, 1, &c_col, &c_row, &out[0], gap ? &g : nullptr);
    else
#endif
      runBoth(i, 1, &c_col, &c_row, &out, gap ? &g : nullptr, q);
    if (gap) *gap = g;
    return out;
  }
  double rx, ry;
  cameraRay(i, rx, ry);
  if (gap) *gap = kNaNf;
  return rayPlane(rx, ry, axis == TriangulationAxis::kColumns ? c_col : c_row,
                  axis == TriangulationAxis::kColumns);
}

cv::Vec3f TriangulationTable::rayPlane(double rx, double ry, float decoded, bool cols) const {
  cv::Vec3f out;
  rayPlaneLanes(1, &rx, &ry, &decoded, cols, &out);
  return out;
}

void TriangulationTable::rayPlaneLanes(std::size_t n, const double* rx, const double* ry,
                                       const float* decoded, bool cols, cv::Vec3f* out) const {
  // Every lane's arithmetic depends on that lane alone, and the same operations run whatever the
  // lane count, so a pixel gets the same bits in a full pass (kPlaneLanes at a time), a sparse
  // update and point() (one at a time). The lanes exist for the divider: one pixel's Newton steps
  // are a chain of dependent divisions (about 14 cycles each), while independent pixels' ones
  // overlap in its pipeline.
  double ax[kPlaneLanes], ay[kPlaneLanes], az[kPlaneLanes], t[kPlaneLanes], c[kPlaneLanes];
  bool ok[kPlaneLanes], converged[kPlaneLanes];
  const double c_max = double(cols ? proj_size_.width - 1 : proj_size_.height - 1);
  const double Tx = T_[0], Ty = T_[1], Tz = T_[2];
  const double f = cols ? pfx_ : pfy_, cc = cols ? pcx_ : pcy_;
  const double Tk = cols ? Tx : Ty;
  for (std::size_t k = 0; k < n; ++k) {
    c[k] = decoded[k];
    // The camera ray's direction in the projector frame; the point at depth t is t a + T there.
    ax[k] = R_(0, 0) * rx[k] + R_(0, 1) * ry[k] + R_(0, 2);
    ay[k] = R_(1, 0) * rx[k] + R_(1, 1) * ry[k] + R_(1, 2);
    az[k] = R_(2, 0) * rx[k] + R_(2, 1) * ry[k] + R_(2, 2);
    // The plane through the projector centre and the decoded column (row) of a pinhole
    // projector: one division, and the answer where the projector has no distortion.
    const double nk = (c[k] - cc) / f;
    const double den = (cols ? ax[k] : ay[k]) - nk * az[k];
    ok[k] = c[k] >= 0 && c[k] <= c_max && std::abs(den) >= 1e-12;  // NaN fails too
    t[k] = ok[k] ? (nk * Tz - Tk) / den : 0.0;
    converged[k] = !proj_distorted_;
  }
  if (proj_distorted_) {
    // The decoded coordinate lies on a curved surface: Newton's method on the depth, with the
    // lens's analytic gradient (Triangulator::rayPlane takes the same steps with a numerical
    // one). From the pinhole plane it converges in two or three steps.
    const LensRow lens(projector_, cols);
    auto step = [&](std::size_t k) {
      const double pz = t[k] * az[k] + Tz;
      const double iz = 1.0 / pz;
      const double x = (t[k] * ax[k] + Tx) * iz, y = (t[k] * ay[k] + Ty) * iz;
      double d, gx, gy;
      lens(x, y, d, gx, gy);
      // d x / d t and d y / d t of the projected point.
      const double dx = (ax[k] - x * az[k]) * iz, dy = (ay[k] - y * az[k]) * iz;
      const double slope = f * (gx * dx + gy * dy);
      // Behind the projector or on a fold of the lens model: no solution (as the exact solver).
      ok[k] = ok[k] && pz > 0 && std::abs(slope) > 0;
      const double s = ok[k] ? (f * d + cc - c[k]) / slope : 0.0;
      t[k] -= s;
      converged[k] = std::abs(s) < kSingleAxisConverged * std::max(1.0, std::abs(t[k]));
    };
    // The steps nearly every pixel needs, for all lanes at once; then each lane to convergence.
    for (int s = 0; s < kSingleAxisLaneSteps; ++s)
      for (std::size_t k = 0; k < n; ++k) step(k);
    for (std::size_t k = 0; k < n; ++k)
      for (int s = kSingleAxisLaneSteps; s < kSingleAxisSteps && ok[k] && !converged[k]; ++s)
        step(k);
  }
  const cv::Vec3f invalid(kNaNf, kNaNf, kNaNf);
  for (std::size_t k = 0; k < n; ++k) {
    // The undecoded coordinate is not checked against the projector image, as the exact solver
    // does not check it: with calibration error a lit point can project a few pixels outside.
    const bool valid = ok[k] && converged[k] && t[k] > 0 && t[k] * az[k] + Tz > 0;
    out[k] = valid ? cv::Vec3f(static_cast<float>(t[k] * rx[k]), static_cast<float>(t[k] * ry[k]),
                               static_cast<float>(t[k]))
                   : invalid;
  }
}

std::expected<void, std::string> TriangulationTable::checkInputs(const cv::Mat& col,
                                                                 const cv::Mat& row,
                                                                 TriangulationAxis axis) const {
  auto check = [&](const cv::Mat& m, const char* name) -> std::expected<void, std::string> {
    if (m.type() != CV_32F || !m.isContinuous())
      return std::unexpected(detail::format(
          "triangulation: {} map must be a continuous CV_32F image (got type {})", name, m.type()));
    if (m.size() != cam_size_)
      return std::unexpected(
          detail::format("triangulation: {} map is {}x{}, but the calibration's camera is {}x{}",
                         name, m.cols, m.rows, cam_size_.width, cam_size_.height));
    return {};
  };
  if (axis != TriangulationAxis::kRows)
    if (auto r = check(col, "column"); !r) return r;
  if (axis != TriangulationAxis::kColumns)
    if (auto r = check(row, "row"); !r) return r;
  return {};
}

std::expected<void, std::string> TriangulationTable::triangulate(const cv::Mat& col,
                                                                 const cv::Mat& row,
                                                                 TriangulationAxis axis,
                                                                 cv::Mat& points,
                                                                 cv::Mat* gap) const {
  if (auto r = checkInputs(col, row, axis); !r) return r;
  points.create(cam_size_, CV_32FC3);
  float* g = nullptr;
  if (gap) {
    gap->create(cam_size_, CV_32F);
    gap->setTo(kNaNf);
    if (axis == TriangulationAxis::kBoth) g = gap->ptr<float>();
  }
  const std::size_t n = static_cast<std::size_t>(cam_size_.area());
  cv::Vec3f* out = points.ptr<cv::Vec3f>();
#if PROCAM_TRIANGULATION_AVX2
  if (axis == TriangulationAxis::kBoth && kernel_ == TriangulationKernel::kAvx2) {
    detail::rayRayRunAvx2(kernelParams(), 0, n, col.ptr<float>(), row.ptr<float>(), &out[0][0], g);
    return {};
  }
#endif
  if (axis == TriangulationAxis::kBoth) {
    constexpr std::size_t kChunk = 1024;
    double q[2 * kChunk];
    for (std::size_t i = 0; i < n; i += kChunk)
      runBoth(i, std::min(kChunk, n - i), col.ptr<float>() + i, row.ptr<float>() + i, out + i,
              g ? g + i : nullptr, q);
    return {};
  }
  // Ray-plane: the camera ray as cameraRay() forms it (the same bits as a sparse update), with
  // the linear parts per column and per row computed once, not a division and a modulo a pixel.
  const bool cols = axis == TriangulationAxis::kColumns;
  const float* decoded = cols ? col.ptr<float>() : row.ptr<float>();
  const std::size_t W = static_cast<std::size_t>(cam_size_.width);
  std::vector<double> lin_x(W);
  for (std::size_t x = 0; x < W; ++x) lin_x[x] = (double(x) - ccx_) / cfx_;
  // Decoded pixels are packed kPlaneLanes at a time (undecoded ones are NaN at once).
  double rx[kPlaneLanes], ry[kPlaneLanes];
  float dec[kPlaneLanes];
  std::size_t at[kPlaneLanes];
  cv::Vec3f pts[kPlaneLanes];
  std::size_t m = 0;
  auto flush = [&] {
    rayPlaneLanes(m, rx, ry, dec, cols, pts);
    for (std::size_t k = 0; k < m; ++k) out[at[k]] = pts[k];
    m = 0;
  };
  for (std::size_t y = 0, i = 0; y < static_cast<std::size_t>(cam_size_.height); ++y) {
    const double lin_y = (double(y) - ccy_) / cfy_;
    for (std::size_t x = 0; x < W; ++x, ++i) {
      if (std::isnan(decoded[i])) {
        out[i] = cv::Vec3f(kNaNf, kNaNf, kNaNf);
        continue;
      }
      rx[m] = lin_x[x] + cdx_[i];
      ry[m] = lin_y + cdy_[i];
      dec[m] = decoded[i];
      at[m++] = i;
      if (m == kPlaneLanes) flush();
    }
  }
  if (m > 0) flush();
  return {};
}

std::expected<void, std::string> TriangulationTable::update(const cv::Mat& col, const cv::Mat& row,
                                                            std::span<const std::int32_t> pixels,
                                                            TriangulationAxis axis, cv::Mat& points,
                                                            cv::Mat* gap) const {
  if (auto r = checkInputs(col, row, axis); !r) return r;
  if (points.type() != CV_32FC3 || points.size() != cam_size_ || !points.isContinuous())
    return std::unexpected("triangulation update: the point map must come from triangulate()");
  if (gap && (gap->type() != CV_32F || gap->size() != cam_size_ || !gap->isContinuous()))
    return std::unexpected("triangulation update: the gap map must come from triangulate()");
  const std::int32_t n = static_cast<std::int32_t>(cam_size_.area());
  for (const std::int32_t p : pixels)
    if (p < 0 || p >= n)
      return std::unexpected(
          detail::format("triangulation update: pixel index {} outside 0..{}", p, n - 1));
  // Scattered pixels taken in list order miss every cache level in all five tables (~270 ns a
  // pixel); in image order they read each table front to back.
  std::vector<std::int32_t> sorted;
  if (!std::is_sorted(pixels.begin(), pixels.end())) {
    sorted = sortedByRow(pixels);
    pixels = sorted;
  }
  const float* c = axis == TriangulationAxis::kRows ? nullptr : col.ptr<float>();
  const float* r = axis == TriangulationAxis::kColumns ? nullptr : row.ptr<float>();
  cv::Vec3f* out = points.ptr<cv::Vec3f>();
  float* g = gap && axis == TriangulationAxis::kBoth ? gap->ptr<float>() : nullptr;
#if PROCAM_TRIANGULATION_AVX2
  if (axis == TriangulationAxis::kBoth && kernel_ == TriangulationKernel::kAvx2) {
    detail::rayRayListedAvx2(kernelParams(), pixels.data(), pixels.size(), c, r, &out[0][0], g);
    return {};
  }
#endif
  if (axis == TriangulationAxis::kBoth) {
    runBothListed(pixels, c, r, out, g);
    return {};
  }
  for (const std::int32_t p : pixels) {
    const std::size_t i = static_cast<std::size_t>(p);
    out[i] = pixel(i, c ? c[i] : kNaNf, r ? r[i] : kNaNf, axis, nullptr);
  }
  return {};
}

std::vector<std::int32_t> TriangulationTable::sortedByRow(
    std::span<const std::int32_t> pixels) const {
  // A counting sort on the image row: two passes over the list, where a comparison sort would
  // cost more than the update itself. Within a row the list order is kept, which is enough: a
  // row's pixels share the table rows they touch.
  const std::size_t W = static_cast<std::size_t>(cam_size_.width);
  std::vector<std::int32_t> start(static_cast<std::size_t>(cam_size_.height) + 1, 0);
  for (const std::int32_t p : pixels) ++start[static_cast<std::size_t>(p) / W + 1];
  for (std::size_t y = 1; y < start.size(); ++y) start[y] += start[y - 1];
  std::vector<std::int32_t> out(pixels.size());
  for (const std::int32_t p : pixels)
    out[static_cast<std::size_t>(start[static_cast<std::size_t>(p) / W]++)] = p;
  return out;
}

cv::Vec3f TriangulationTable::point(int x, int y, float col, float row, TriangulationAxis axis,
                                    float* gap) const {
  if (x < 0 || y < 0 || x >= cam_size_.width || y >= cam_size_.height) {
    if (gap) *gap = kNaNf;
    return {kNaNf, kNaNf, kNaNf};
  }
  return pixel(static_cast<std::size_t>(y) * cam_size_.width + x, col, row, axis, gap);
}

}  // namespace procam::vision
