#include "vision/triangulation_table.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include <opencv2/core/hal/intrin.hpp>

#include "vision/calib_format.hpp"

namespace procam::vision {

namespace {

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
constexpr int kSingleAxisSteps = 3;  // fixed-point steps; each shrinks the error ~100x (see test)

}  // namespace

std::expected<TriangulationTable, std::string> TriangulationTable::build(const ProCamRig& rig) {
  if (auto r = rig.validate(); !r) return std::unexpected("triangulation table: " + r.error());
  if (rig.camera.size.width < 1 || rig.camera.size.height < 1)
    return std::unexpected("triangulation table: camera image size is unknown (0x0)");
  if (rig.projector.size.width < 2 || rig.projector.size.height < 2)
    return std::unexpected(detail::format(
        "triangulation table: projector size {}x{} is unknown or too small; give it (--proj WxH)",
        rig.projector.size.width, rig.projector.size.height));
  TriangulationTable t;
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
  if (t.proj_distorted_) {
    const int PW = t.proj_size_.width;
    t.proj_delta_.resize(static_cast<std::size_t>(t.proj_size_.area()));
    cv::parallel_for_(cv::Range(0, t.proj_size_.height), [&](const cv::Range& rows) {
      for (int y = rows.start; y < rows.end; ++y)
        for (int x = 0; x < PW; ++x) {
          const cv::Point2d q = rig.projector.pixelToNormalized({double(x), double(y)});
          if (!std::isfinite(q.x)) ok = false;
          t.proj_delta_[static_cast<std::size_t>(y) * PW + x] =
              cv::Vec2f(static_cast<float>(q.x - (x - t.pcx_) / t.pfx_),
                        static_cast<float>(q.y - (y - t.pcy_) / t.pfy_));
        }
    });
  }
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

bool TriangulationTable::undistortProjector(double px, double py, double& xn, double& yn) const {
  // Written so that NaN fails the test.
  if (!(px >= 0 && py >= 0 && px <= double(proj_size_.width - 1) &&
        py <= double(proj_size_.height - 1)))
    return false;
  xn = (px - pcx_) / pfx_;
  yn = (py - pcy_) / pfy_;
  if (!proj_distorted_) return true;
  const int W = proj_size_.width;
  const int x0 = std::min(static_cast<int>(px), proj_size_.width - 2);
  const int y0 = std::min(static_cast<int>(py), proj_size_.height - 2);
  const float fx = static_cast<float>(px - x0), fy = static_cast<float>(py - y0);
  const cv::Vec2f* p = proj_delta_.data() + static_cast<std::size_t>(y0) * W + x0;
  const cv::Vec2f top = p[0] + (p[1] - p[0]) * fx;
  const cv::Vec2f bot = p[W] + (p[W + 1] - p[W]) * fx;
  const cv::Vec2f v = top + (bot - top) * fy;
  xn += v[0];
  yn += v[1];
  return true;
}

namespace {

// Ray-ray for one pixel from its camera ray r = (rx, ry, 1) and undistorted projector point
// q = (qx, qy, 1): a = R r, u = a x q, v = q x T, t = (v . u) / (u . u). The scalar form of the
// vector loop in runBoth() (tails, and targets without 64-bit float SIMD).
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
    double t = (vx * ux + vy * uy + vz * uz) / uu;
    // In front of both devices (NaN fails the test).
    if (!(t > 0 && t * az + Tz > 0)) t = std::numeric_limits<double>::quiet_NaN();
    out = cv::Vec3f(static_cast<float>(t * rx), static_cast<float>(t * ry), static_cast<float>(t));
    // The gap in float, as the vector loop computes it, so full and sparse updates agree.
    if (gap)
      *gap = std::isnan(t) ? kNaNf
                           : std::abs(static_cast<float>(Tx * ux + Ty * uy + Tz * uz)) /
                                 std::sqrt(static_cast<float>(uu));
  }
};

}  // namespace

void TriangulationTable::runBoth(std::size_t first, std::size_t n, const float* col,
                                 const float* row, cv::Vec3f* out, float* gap, double* q) const {
  // Pass 1: projector undistortion (table gathers) into q, as two planes qx = q[k], qy = q[n + k]
  // for the vector loads of pass 2. Written out here rather than calling undistortProjector():
  // this loop is the hot path and the call did not inline.
  double* qxs = q;
  double* qys = q + n;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const float maxx = float(proj_size_.width - 1), maxy = float(proj_size_.height - 1);
  const int PW = proj_size_.width;
  const double ipfx = 1.0 / pfx_, ipfy = 1.0 / pfy_;
  for (std::size_t k = 0; k < n; ++k) {
    const float px = col[k], py = row[k];
    if (!(px >= 0 && py >= 0 && px <= maxx && py <= maxy)) {  // NaN fails too
      qxs[k] = qys[k] = nan;
      continue;
    }
    double qx = (double(px) - pcx_) * ipfx, qy = (double(py) - pcy_) * ipfy;
    if (proj_distorted_) {
      const int x0 = std::min(static_cast<int>(px), PW - 2);
      const int y0 = std::min(static_cast<int>(py), proj_size_.height - 2);
      const float fx = px - float(x0), fy = py - float(y0);
      const float* p = &proj_delta_[static_cast<std::size_t>(y0) * PW + x0][0];
      const float* b = p + 2 * PW;
      const float tx = p[0] + (p[2] - p[0]) * fx, ty = p[1] + (p[3] - p[1]) * fx;
      const float bx = b[0] + (b[2] - b[0]) * fx, by = b[1] + (b[3] - b[1]) * fx;
      qx += tx + (bx - tx) * fy;
      qy += ty + (by - ty) * fy;
    }
    qxs[k] = qx;
    qys[k] = qy;
  }
  // Pass 2: the arithmetic, one image row segment at a time so the camera pixel's x advances
  // without a test (a division per pixel would cost more than the rest).
  const RayRay one{R_, T_[0], T_[1], T_[2]};
  const std::size_t W = static_cast<std::size_t>(cam_size_.width);
  const double inv_fx = 1.0 / cfx_;
  const float* cdx = cdx_.data() + first;
  const float* cdy = cdy_.data() + first;
  for (std::size_t k0 = 0; k0 < n;) {
    const std::size_t x0 = (first + k0) % W, y = (first + k0) / W;
    const std::size_t k1 = std::min(n, k0 + (W - x0));
    const double lin_y = (double(y) - ccy_) / cfy_;
    std::size_t k = k0;
#if CV_SIMD128_64F
    // Four pixels an iteration in two double lanes (SSE2, NEON on AArch64): double precision is
    // what keeps the table within 0.01 mm of exact (see the header); the results go out as float.
    {
      using cv::v_float32x4;
      using cv::v_float64x2;
      const v_float64x2 R00 = cv::v_setall_f64(R_(0, 0)), R01 = cv::v_setall_f64(R_(0, 1)),
                        R02 = cv::v_setall_f64(R_(0, 2)), R10 = cv::v_setall_f64(R_(1, 0)),
                        R11 = cv::v_setall_f64(R_(1, 1)), R12 = cv::v_setall_f64(R_(1, 2)),
                        R20 = cv::v_setall_f64(R_(2, 0)), R21 = cv::v_setall_f64(R_(2, 1)),
                        R22 = cv::v_setall_f64(R_(2, 2));
      const v_float64x2 Tx = cv::v_setall_f64(T_[0]), Ty = cv::v_setall_f64(T_[1]),
                        Tz = cv::v_setall_f64(T_[2]);
      const v_float64x2 zero = cv::v_setzero_f64(), vnan = cv::v_setall_f64(nan);
      const v_float64x2 ccx = cv::v_setall_f64(ccx_), ifx = cv::v_setall_f64(inv_fx),
                        ly = cv::v_setall_f64(lin_y);
      struct Two {
        v_float64x2 x, y, z, tu, uu;
      };
      auto two = [&](std::size_t kk, double xs) {
        const v_float64x2 rx =
            (v_float64x2(xs, xs + 1) - ccx) * ifx + cv::v_cvt_f64(cv::v_load_low(cdx + kk));
        const v_float64x2 ry = ly + cv::v_cvt_f64(cv::v_load_low(cdy + kk));
        const v_float64x2 ax = R00 * rx + R01 * ry + R02;
        const v_float64x2 ay = R10 * rx + R11 * ry + R12;
        const v_float64x2 az = R20 * rx + R21 * ry + R22;
        const v_float64x2 qx = cv::v_load(qxs + kk), qy = cv::v_load(qys + kk);
        const v_float64x2 ux = ay - az * qy, uy = az * qx - ax, uz = ax * qy - ay * qx;
        const v_float64x2 vx = qy * Tz - Ty, vy = Tx - qx * Tz, vz = qx * Ty - qy * Tx;
        const v_float64x2 uu = ux * ux + uy * uy + uz * uz;
        v_float64x2 t = (vx * ux + vy * uy + vz * uz) / uu;
        t = cv::v_select((t > zero) & (t * az + Tz > zero), t, vnan);
        return Two{t * rx, t * ry, t, Tx * ux + Ty * uy + Tz * uz, uu};
      };
      const v_float32x4 fnan = cv::v_setall_f32(kNaNf);
      for (double xs = double(x0); k + 4 <= k1; k += 4, xs += 4) {
        const Two a = two(k, xs), b = two(k + 2, xs + 2);
        const v_float32x4 z = cv::v_cvt_f32(a.z, b.z);
        cv::v_store_interleave(&out[k][0], cv::v_cvt_f32(a.x, b.x), cv::v_cvt_f32(a.y, b.y), z);
        if (gap) {
          // The gap is a quality figure: float is plenty.
          const v_float32x4 g =
              cv::v_abs(cv::v_cvt_f32(a.tu, b.tu)) / cv::v_sqrt(cv::v_cvt_f32(a.uu, b.uu));
          cv::v_store(gap + k, cv::v_select(z == z, g, fnan));
        }
      }
    }
#endif
    for (; k < k1; ++k) {
      const double rx = (double(x0 + (k - k0)) - ccx_) * inv_fx + cdx[k];
      one(rx, lin_y + cdy[k], qxs[k], qys[k], out[k], gap ? gap + k : nullptr);
    }
    k0 = k1;
  }
}

cv::Vec3f TriangulationTable::pixel(std::size_t i, float c_col, float c_row, TriangulationAxis axis,
                                    float* gap) const {
  if (axis == TriangulationAxis::kBoth) {
    double q[2];
    cv::Vec3f out;
    float g = kNaNf;
    runBoth(i, 1, &c_col, &c_row, &out, gap ? &g : nullptr, q);
    if (gap) *gap = g;
    return out;
  }
  double rx, ry;
  cameraRay(i, rx, ry);
  const double ax = R_(0, 0) * rx + R_(0, 1) * ry + R_(0, 2);
  const double ay = R_(1, 0) * rx + R_(1, 1) * ry + R_(1, 2);
  const double az = R_(2, 0) * rx + R_(2, 1) * ry + R_(2, 2);
  const double Tx = T_[0], Ty = T_[1], Tz = T_[2];
  const bool cols = axis == TriangulationAxis::kColumns;
  const double c = cols ? c_col : c_row;
  const double ak = cols ? ax : ay, Tk = cols ? Tx : Ty;
  const double other_max = double(cols ? proj_size_.height - 1 : proj_size_.width - 1);
  // The undecoded coordinate: start at the principal point (or the image centre when that lies
  // outside the image), then refine along the pixel's epipolar line.
  double other = cols ? pcy_ : pcx_;
  if (!(other >= 0 && other <= other_max)) other = 0.5 * other_max;
  const int steps = proj_distorted_ ? kSingleAxisSteps : 0;
  double t = std::numeric_limits<double>::quiet_NaN();
  for (int s = 0; s <= steps; ++s) {
    double qx, qy;
    const bool ok =
        cols ? undistortProjector(c, other, qx, qy) : undistortProjector(other, c, qx, qy);
    if (!ok) {
      t = std::numeric_limits<double>::quiet_NaN();
      break;
    }
    const double q = cols ? qx : qy;
    t = (q * Tz - Tk) / (ak - q * az);
    if (s == steps) break;
    // Where this point lands in the projector image, distorted: the next guess of `other`.
    const double pz = t * az + Tz;
    const cv::Point2d d = projector_.normalizedToPixel({(t * ax + Tx) / pz, (t * ay + Ty) / pz});
    other = std::clamp(cols ? d.y : d.x, 0.0, other_max);
  }
  if (gap) *gap = kNaNf;
  if (!(t > 0) || !(t * az + Tz > 0)) return {kNaNf, kNaNf, kNaNf};
  return cv::Vec3f(static_cast<float>(t * rx), static_cast<float>(t * ry), static_cast<float>(t));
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
  if (axis == TriangulationAxis::kBoth) {
    constexpr std::size_t kChunk = 1024;
    double q[2 * kChunk];
    for (std::size_t i = 0; i < n; i += kChunk)
      runBoth(i, std::min(kChunk, n - i), col.ptr<float>() + i, row.ptr<float>() + i, out + i,
              g ? g + i : nullptr, q);
    return {};
  }
  const float* c = axis == TriangulationAxis::kColumns ? col.ptr<float>() : nullptr;
  const float* r = axis == TriangulationAxis::kRows ? row.ptr<float>() : nullptr;
  for (std::size_t i = 0; i < n; ++i)
    out[i] = pixel(i, c ? c[i] : kNaNf, r ? r[i] : kNaNf, axis, nullptr);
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
  const float* c = axis == TriangulationAxis::kRows ? nullptr : col.ptr<float>();
  const float* r = axis == TriangulationAxis::kColumns ? nullptr : row.ptr<float>();
  cv::Vec3f* out = points.ptr<cv::Vec3f>();
  float* g = gap && axis == TriangulationAxis::kBoth ? gap->ptr<float>() : nullptr;
  for (const std::int32_t p : pixels) {
    const std::size_t i = static_cast<std::size_t>(p);
    out[i] = pixel(i, c ? c[i] : kNaNf, r ? r[i] : kNaNf, axis, g ? g + i : nullptr);
  }
  return {};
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
