// The table's ray-ray kernel in AVX2 and FMA: eight pixels an iteration, chosen at run time
// (vision/triangulation_kernel.cpp). This file alone is compiled with -mavx2 -mfma
// (vision/CMakeLists.txt); see triangulation_kernel.hpp for why it includes nothing else.
//
// Work per pixel, and where precision is needed:
// - Projector undistortion, q = l - c(l) + e(p) (as in TriangulationTable::projectorPoints), in
//   eight float lanes; the bilinear residual's four nodes are two 16-byte loads a pixel,
//   transposed in registers (AVX2's gathers fetch element by element: eight gathers of eight
//   for the same data).
// - q itself, the camera ray r and a = R r are double, four lanes: u = a x q is a small cross
//   product of two nearly parallel rays (baseline / distance of |a| |q|: 0.015 at 5 m with a 75 mm
//   baseline), so its components lose three to four digits to cancellation; computed from double
//   inputs with FMA they keep float's relative precision and more.
// - Everything after u is float, eight lanes: v = q x T, t = (v . u) / (u . u), X = t r and the
//   gap |T . u| / |u|. v and u are both normal to the (nearly) epipolar plane through a, q and T,
//   so they are nearly parallel and the dot products add terms of one sign in effect: no
//   cancellation, a few float roundings (6e-8 each) of relative error in t, about 1-2 um at 5 m
//   against the 10 um budget. The generic kernel keeps v and the dot products in double; the
//   two agree to a few parts in 10^7 of the distance (tests/vision/triangul_kernel_test.cpp).
#include "vision/triangulation_kernel.hpp"

#if PROCAM_TRIANGULATION_AVX2
#if !defined(__AVX2__) || !defined(__FMA__)
#error "vision/triangulation_avx2.cpp needs -mavx2 -mfma (set in vision/CMakeLists.txt)"
#endif
#include <immintrin.h>

namespace procam::vision::detail {
namespace {

#define PROCAM_INLINE inline __attribute__((always_inline))

// Everything an iteration needs, broadcast once a call.
struct Kernel {
  __m256 maxx, maxy, fpcx, fpcy, fipfx, fipfy;
  __m256 a1, a2, a3, k4, k5, k6, tp1, tp2, p1, p2, one, two;
  __m256 ux, uy, fnan, fTx, fTy, fTz, fR20, fR21, fR22, fccx, fccy, fifx, fify;
  __m256i ilast, jlast, nx2;
  __m256d pcx, pcy, ipfx, ipfy, ccx, ccy, ifx, ify;
  __m256d R00, R01, R02, R10, R11, R12, R20, R21, R22;
  const float* grid;
  std::size_t row_stride;
  bool distorted, rational;

  explicit Kernel(const TriangulationKernelParams& p)
      : maxx(_mm256_set1_ps(p.maxx)),
        maxy(_mm256_set1_ps(p.maxy)),
        fpcx(_mm256_set1_ps(float(p.pcx))),
        fpcy(_mm256_set1_ps(float(p.pcy))),
        fipfx(_mm256_set1_ps(float(p.ipfx))),
        fipfy(_mm256_set1_ps(float(p.ipfy))),
        a1(_mm256_set1_ps(p.a1)),
        a2(_mm256_set1_ps(p.a2)),
        a3(_mm256_set1_ps(p.a3)),
        k4(_mm256_set1_ps(p.k4)),
        k5(_mm256_set1_ps(p.k5)),
        k6(_mm256_set1_ps(p.k6)),
        tp1(_mm256_set1_ps(p.tp1)),
        tp2(_mm256_set1_ps(p.tp2)),
        p1(_mm256_set1_ps(p.p1)),
        p2(_mm256_set1_ps(p.p2)),
        one(_mm256_set1_ps(1.0f)),
        two(_mm256_set1_ps(2.0f)),
        ux(_mm256_set1_ps(p.grid_ux)),
        uy(_mm256_set1_ps(p.grid_uy)),
        fnan(_mm256_set1_ps(__builtin_nanf(""))),
        fTx(_mm256_set1_ps(float(p.T[0]))),
        fTy(_mm256_set1_ps(float(p.T[1]))),
        fTz(_mm256_set1_ps(float(p.T[2]))),
        fR20(_mm256_set1_ps(float(p.R[6]))),
        fR21(_mm256_set1_ps(float(p.R[7]))),
        fR22(_mm256_set1_ps(float(p.R[8]))),
        fccx(_mm256_set1_ps(float(p.ccx))),
        fccy(_mm256_set1_ps(float(p.ccy))),
        fifx(_mm256_set1_ps(float(p.ifx))),
        fify(_mm256_set1_ps(float(p.ify))),
        ilast(_mm256_set1_epi32(p.grid_nx - 1)),
        jlast(_mm256_set1_epi32(p.grid_ny - 1)),
        nx2(_mm256_set1_epi32(2 * (p.grid_nx + 1))),
        pcx(_mm256_set1_pd(p.pcx)),
        pcy(_mm256_set1_pd(p.pcy)),
        ipfx(_mm256_set1_pd(p.ipfx)),
        ipfy(_mm256_set1_pd(p.ipfy)),
        ccx(_mm256_set1_pd(p.ccx)),
        ccy(_mm256_set1_pd(p.ccy)),
        ifx(_mm256_set1_pd(p.ifx)),
        ify(_mm256_set1_pd(p.ify)),
        R00(_mm256_set1_pd(p.R[0])),
        R01(_mm256_set1_pd(p.R[1])),
        R02(_mm256_set1_pd(p.R[2])),
        R10(_mm256_set1_pd(p.R[3])),
        R11(_mm256_set1_pd(p.R[4])),
        R12(_mm256_set1_pd(p.R[5])),
        R20(_mm256_set1_pd(p.R[6])),
        R21(_mm256_set1_pd(p.R[7])),
        R22(_mm256_set1_pd(p.R[8])),
        grid(p.grid),
        row_stride(2 * static_cast<std::size_t>(p.grid_nx + 1)),
        distorted(p.distorted),
        rational(p.k4 != 0 || p.k5 != 0 || p.k6 != 0) {}

  // The residual-minus-displacement correction (dx, dy) of eight in-range projector pixels.
  PROCAM_INLINE void correction(__m256 px, __m256 py, __m256& dx, __m256& dy) const {
    const __m256 x = _mm256_mul_ps(_mm256_sub_ps(px, fpcx), fipfx);
    const __m256 y = _mm256_mul_ps(_mm256_sub_ps(py, fpcy), fipfy);
    const __m256 xy = _mm256_mul_ps(x, y);
    const __m256 r2 = _mm256_fmadd_ps(x, x, _mm256_mul_ps(y, y));
    const __m256 num = _mm256_mul_ps(r2, _mm256_fmadd_ps(r2, _mm256_fmadd_ps(r2, a3, a2), a1));
    const __m256 den =
        _mm256_fmadd_ps(r2, _mm256_fmadd_ps(r2, _mm256_fmadd_ps(r2, k6, k5), k4), one);
    // Without k4..k6 the denominator is exactly 1, and so is skipping the division.
    const __m256 rad = rational ? _mm256_div_ps(num, den) : num;
    const __m256 cx = _mm256_fmadd_ps(
        x, rad,
        _mm256_fmadd_ps(tp1, xy, _mm256_mul_ps(p2, _mm256_fmadd_ps(_mm256_mul_ps(two, x), x, r2))));
    const __m256 cy = _mm256_fmadd_ps(
        y, rad,
        _mm256_fmadd_ps(p1, _mm256_fmadd_ps(_mm256_mul_ps(two, y), y, r2), _mm256_mul_ps(tp2, xy)));
    // Grid cell and position in it.
    const __m256 u = _mm256_mul_ps(px, ux), v = _mm256_mul_ps(py, uy);
    const __m256i i = _mm256_min_epi32(_mm256_cvttps_epi32(u), ilast);
    const __m256i j = _mm256_min_epi32(_mm256_cvttps_epi32(v), jlast);
    const __m256 fu = _mm256_sub_ps(u, _mm256_cvtepi32_ps(i));
    const __m256 fv = _mm256_sub_ps(v, _mm256_cvtepi32_ps(j));
    alignas(32) std::int32_t at[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(at),
                       _mm256_add_epi32(_mm256_mullo_epi32(j, nx2), _mm256_add_epi32(i, i)));
    // Pixel m and m + 4 share a register (low and high 128-bit lanes), so the in-lane 4x4
    // transposes below give each node's ex and ey for pixels 0-3 | 4-7, in order.
    __m256 top[4], bot[4];
    for (int m = 0; m < 4; ++m) {
      const float* g0 = grid + at[m];
      const float* g4 = grid + at[m + 4];
      top[m] = _mm256_loadu2_m128(g4, g0);  // ex, ey at node (i, j), then at (i + 1, j)
      bot[m] = _mm256_loadu2_m128(g4 + row_stride, g0 + row_stride);
    }
    __m256 tx0, ty0, tx1, ty1, bx0, by0, bx1, by1;
    transpose(top, tx0, ty0, tx1, ty1);
    transpose(bot, bx0, by0, bx1, by1);
    const __m256 tx = _mm256_fmadd_ps(_mm256_sub_ps(tx1, tx0), fu, tx0);
    const __m256 ty = _mm256_fmadd_ps(_mm256_sub_ps(ty1, ty0), fu, ty0);
    const __m256 bx = _mm256_fmadd_ps(_mm256_sub_ps(bx1, bx0), fu, bx0);
    const __m256 by = _mm256_fmadd_ps(_mm256_sub_ps(by1, by0), fu, by0);
    dx = _mm256_sub_ps(_mm256_fmadd_ps(_mm256_sub_ps(bx, tx), fv, tx), cx);
    dy = _mm256_sub_ps(_mm256_fmadd_ps(_mm256_sub_ps(by, ty), fv, ty), cy);
  }

  static PROCAM_INLINE void transpose(const __m256 (&r)[4], __m256& c0, __m256& c1, __m256& c2,
                                      __m256& c3) {
    const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpacklo_ps(r[2], r[3]);
    const __m256 t2 = _mm256_unpackhi_ps(r[0], r[1]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    c0 = _mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(t0), _mm256_castps_pd(t1)));
    c1 = _mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(t0), _mm256_castps_pd(t1)));
    c2 = _mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(t2), _mm256_castps_pd(t3)));
    c3 = _mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(t2), _mm256_castps_pd(t3)));
  }

  // u = a x q for four pixels, in double, returned as float.
  PROCAM_INLINE void cross(__m128 px, __m128 py, __m128 dx, __m128 dy, __m256d x, __m256d y,
                           __m128 cdx, __m128 cdy, __m128& ux_f, __m128& uy_f, __m128& uz_f) const {
    const __m256d qx =
        _mm256_fmadd_pd(_mm256_sub_pd(_mm256_cvtps_pd(px), pcx), ipfx, _mm256_cvtps_pd(dx));
    const __m256d qy =
        _mm256_fmadd_pd(_mm256_sub_pd(_mm256_cvtps_pd(py), pcy), ipfy, _mm256_cvtps_pd(dy));
    const __m256d rx = _mm256_fmadd_pd(_mm256_sub_pd(x, ccx), ifx, _mm256_cvtps_pd(cdx));
    const __m256d ry = _mm256_fmadd_pd(_mm256_sub_pd(y, ccy), ify, _mm256_cvtps_pd(cdy));
    const __m256d ax = _mm256_fmadd_pd(R00, rx, _mm256_fmadd_pd(R01, ry, R02));
    const __m256d ay = _mm256_fmadd_pd(R10, rx, _mm256_fmadd_pd(R11, ry, R12));
    const __m256d az = _mm256_fmadd_pd(R20, rx, _mm256_fmadd_pd(R21, ry, R22));
    ux_f = _mm256_cvtpd_ps(_mm256_fnmadd_pd(az, qy, ay));                    // ay - az qy
    uy_f = _mm256_cvtpd_ps(_mm256_fmsub_pd(az, qx, ax));                     // az qx - ax
    uz_f = _mm256_cvtpd_ps(_mm256_fmsub_pd(ax, qy, _mm256_mul_pd(ay, qx)));  // ax qy - ay qx
  }

  // Eight pixels: decoded projector coordinates, camera ray corrections, camera pixel
  // coordinates (x0..x3, x4..x7 and likewise y, as doubles, and all eight as floats); 24 floats
  // of points and 8 of gap out.
  template <bool kGap>
  PROCAM_INLINE void eight(__m256 px, __m256 py, __m256 cdx, __m256 cdy, __m256d x_lo, __m256d x_hi,
                           __m256d y_lo, __m256d y_hi, __m256 xf, __m256 yf, float* out,
                           float* gap) const {
    // NaN fails every ordered comparison, so NaN inputs are invalid too.
    const __m256 ok = _mm256_and_ps(
        _mm256_and_ps(_mm256_cmp_ps(px, _mm256_setzero_ps(), _CMP_GE_OQ),
                      _mm256_cmp_ps(py, _mm256_setzero_ps(), _CMP_GE_OQ)),
        _mm256_and_ps(_mm256_cmp_ps(px, maxx, _CMP_LE_OQ), _mm256_cmp_ps(py, maxy, _CMP_LE_OQ)));
    px = _mm256_and_ps(px, ok);  // 0 where invalid: keeps the grid loads inside the grid
    py = _mm256_and_ps(py, ok);
    __m256 dx = _mm256_setzero_ps(), dy = _mm256_setzero_ps();
    if (distorted) correction(px, py, dx, dy);
    dx = _mm256_blendv_ps(fnan, dx, ok);  // NaN q where invalid, so NaN everything after it
    dy = _mm256_blendv_ps(fnan, dy, ok);

    __m128 ux_lo, uy_lo, uz_lo, ux_hi, uy_hi, uz_hi;
    cross(_mm256_castps256_ps128(px), _mm256_castps256_ps128(py), _mm256_castps256_ps128(dx),
          _mm256_castps256_ps128(dy), x_lo, y_lo, _mm256_castps256_ps128(cdx),
          _mm256_castps256_ps128(cdy), ux_lo, uy_lo, uz_lo);
    cross(_mm256_extractf128_ps(px, 1), _mm256_extractf128_ps(py, 1), _mm256_extractf128_ps(dx, 1),
          _mm256_extractf128_ps(dy, 1), x_hi, y_hi, _mm256_extractf128_ps(cdx, 1),
          _mm256_extractf128_ps(cdy, 1), ux_hi, uy_hi, uz_hi);
    const __m256 uxv = _mm256_set_m128(ux_hi, ux_lo);
    const __m256 uyv = _mm256_set_m128(uy_hi, uy_lo);
    const __m256 uzv = _mm256_set_m128(uz_hi, uz_lo);

    // Float from here on (see the top of the file). q, r and a's z in float for v, the outputs
    // and the in-front test: relative precision is all they need.
    const __m256 qx = _mm256_fmadd_ps(_mm256_sub_ps(px, fpcx), fipfx, dx);
    const __m256 qy = _mm256_fmadd_ps(_mm256_sub_ps(py, fpcy), fipfy, dy);

    const __m256 rx = _mm256_fmadd_ps(_mm256_sub_ps(xf, fccx), fifx, cdx);
    const __m256 ry = _mm256_fmadd_ps(_mm256_sub_ps(yf, fccy), fify, cdy);
    const __m256 az = _mm256_fmadd_ps(fR20, rx, _mm256_fmadd_ps(fR21, ry, fR22));
    const __m256 vx = _mm256_fmsub_ps(qy, fTz, fTy);                     // qy Tz - Ty
    const __m256 vy = _mm256_fnmadd_ps(qx, fTz, fTx);                    // Tx - qx Tz
    const __m256 vz = _mm256_fmsub_ps(qx, fTy, _mm256_mul_ps(qy, fTx));  // qx Ty - qy Tx
    const __m256 uu = _mm256_fmadd_ps(uxv, uxv, _mm256_fmadd_ps(uyv, uyv, _mm256_mul_ps(uzv, uzv)));
    const __m256 vu = _mm256_fmadd_ps(vx, uxv, _mm256_fmadd_ps(vy, uyv, _mm256_mul_ps(vz, uzv)));
    __m256 t = _mm256_div_ps(vu, uu);
    // In front of both devices (NaN fails the test).
    const __m256 front =
        _mm256_and_ps(_mm256_cmp_ps(t, _mm256_setzero_ps(), _CMP_GT_OQ),
                      _mm256_cmp_ps(_mm256_fmadd_ps(t, az, fTz), _mm256_setzero_ps(), _CMP_GT_OQ));
    t = _mm256_blendv_ps(fnan, t, front);
    storeXyz(_mm256_mul_ps(t, rx), _mm256_mul_ps(t, ry), t, out);
    if (kGap) {
      // A quality figure: float is plenty.
      const __m256 tu =
          _mm256_fmadd_ps(fTx, uxv, _mm256_fmadd_ps(fTy, uyv, _mm256_mul_ps(fTz, uzv)));
      const __m256 absmask = _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff));
      const __m256 g = _mm256_div_ps(_mm256_and_ps(tu, absmask), _mm256_sqrt_ps(uu));
      _mm256_storeu_ps(gap, _mm256_blendv_ps(fnan, g, front));
    }
  }

  // x0 y0 z0 x1 y1 z1 ... x7 y7 z7 from three vectors: each 128-bit lane interleaves its four
  // pixels into three registers' worth, then the halves are put in order.
  static PROCAM_INLINE void storeXyz(__m256 x, __m256 y, __m256 z, float* out) {
    const __m256 xy_lo = _mm256_unpacklo_ps(x, y);                           // x0 y0 x1 y1
    const __m256 xy_hi = _mm256_unpackhi_ps(x, y);                           // x2 y2 x3 y3
    const __m256 s = _mm256_shuffle_ps(z, xy_lo, _MM_SHUFFLE(3, 2, 1, 0));   // z0 z1 x1 y1
    const __m256 s2 = _mm256_shuffle_ps(z, xy_hi, _MM_SHUFFLE(3, 2, 3, 2));  // z2 z3 x3 y3
    const __m256 o0 = _mm256_shuffle_ps(xy_lo, s, _MM_SHUFFLE(2, 0, 1, 0));  // x0 y0 z0 x1
    const __m256 o1 = _mm256_shuffle_ps(s, xy_hi, _MM_SHUFFLE(1, 0, 1, 3));  // y1 z1 x2 y2
    const __m256 o2 = _mm256_shuffle_ps(s2, s2, _MM_SHUFFLE(1, 3, 2, 0));    // z2 x3 y3 z3
    _mm256_storeu_ps(out, _mm256_permute2f128_ps(o0, o1, 0x20));
    _mm256_storeu_ps(out + 8, _mm256_permute2f128_ps(o2, o0, 0x30));
    _mm256_storeu_ps(out + 16, _mm256_permute2f128_ps(o1, o2, 0x31));
  }

  template <bool kGap>
  void run(std::size_t first, std::size_t n, const float* col, const float* row, const float* cdx,
           const float* cdy, std::size_t W, float* out, float* gap) const {
    const __m256d lane_lo = _mm256_setr_pd(0, 1, 2, 3), lane_hi = _mm256_setr_pd(4, 5, 6, 7);
    const __m256 lanes = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7);
    for (std::size_t k0 = 0; k0 < n;) {
      const std::size_t x0 = (first + k0) % W, yi = (first + k0) / W;
      const std::size_t k1 = k0 + (W - x0) < n ? k0 + (W - x0) : n;  // the end of this row
      const __m256d y = _mm256_set1_pd(double(yi));
      const __m256 yf = _mm256_set1_ps(float(yi));
      std::size_t k = k0;
      for (; k + 8 <= k1; k += 8) {
        const __m256d xs = _mm256_set1_pd(double(x0 + (k - k0)));
        eight<kGap>(_mm256_loadu_ps(col + k), _mm256_loadu_ps(row + k), _mm256_loadu_ps(cdx + k),
                    _mm256_loadu_ps(cdy + k), _mm256_add_pd(xs, lane_lo),
                    _mm256_add_pd(xs, lane_hi), y, y,
                    _mm256_add_ps(_mm256_set1_ps(float(x0 + (k - k0))), lanes), yf, out + 3 * k,
                    kGap ? gap + k : nullptr);
      }
      if (k < k1) {
        // The row's last few pixels go through the same vector arithmetic, padded with invalid
        // ones, so a pixel's bits do not depend on where a call's range ends.
        alignas(32) float pc[8], pr[8], cx[8], cy[8], o[24], g[8];
        const std::size_t m = k1 - k;
        for (std::size_t l = 0; l < 8; ++l) {
          pc[l] = l < m ? col[k + l] : __builtin_nanf("");
          pr[l] = l < m ? row[k + l] : __builtin_nanf("");
          cx[l] = l < m ? cdx[k + l] : 0.0f;
          cy[l] = l < m ? cdy[k + l] : 0.0f;
        }
        const __m256d xs = _mm256_set1_pd(double(x0 + (k - k0)));
        eight<kGap>(_mm256_load_ps(pc), _mm256_load_ps(pr), _mm256_load_ps(cx), _mm256_load_ps(cy),
                    _mm256_add_pd(xs, lane_lo), _mm256_add_pd(xs, lane_hi), y, y,
                    _mm256_add_ps(_mm256_set1_ps(float(x0 + (k - k0))), lanes), yf, o, g);
        for (std::size_t l = 0; l < m; ++l) {
          for (int c = 0; c < 3; ++c) out[3 * (k + l) + c] = o[3 * l + c];
          if (kGap) gap[k + l] = g[l];
        }
      }
      k0 = k1;
    }
  }

  template <bool kGap>
  void listed(const std::int32_t* pixels, std::size_t count, const float* col, const float* row,
              const float* cdx, const float* cdy, std::int32_t W, float* out, float* gap) const {
    // Packed into batches first (the last group of eight padded with invalid pixels), then run,
    // then scattered back: the packing loop's loads are independent, so their cache misses
    // overlap, where packing eight between two runs of the arithmetic would wait on each.
    constexpr std::size_t kBatch = 256;
    alignas(32) float pc[kBatch], pr[kBatch], cx[kBatch], cy[kBatch], o[3 * kBatch], g[kBatch];
    alignas(32) std::int32_t xs[kBatch], ys[kBatch];
    for (std::size_t b0 = 0; b0 < count; b0 += kBatch) {
      const std::size_t m = count - b0 < kBatch ? count - b0 : kBatch;
      for (std::size_t l = 0; l < m; ++l) {
        const std::int32_t i = pixels[b0 + l];
        pc[l] = col[i];
        pr[l] = row[i];
        cx[l] = cdx[i];
        cy[l] = cdy[i];
        xs[l] = i % W;
        ys[l] = i / W;
      }
      const std::size_t padded = (m + 7) & ~std::size_t(7);
      for (std::size_t l = m; l < padded; ++l) {
        pc[l] = pr[l] = __builtin_nanf("");
        cx[l] = cy[l] = 0.0f;
        xs[l] = ys[l] = 0;
      }
      for (std::size_t l = 0; l < padded; l += 8) {
        const __m256i xi = _mm256_load_si256(reinterpret_cast<const __m256i*>(xs + l));
        const __m256i yi = _mm256_load_si256(reinterpret_cast<const __m256i*>(ys + l));
        eight<kGap>(_mm256_load_ps(pc + l), _mm256_load_ps(pr + l), _mm256_load_ps(cx + l),
                    _mm256_load_ps(cy + l), _mm256_cvtepi32_pd(_mm256_castsi256_si128(xi)),
                    _mm256_cvtepi32_pd(_mm256_extracti128_si256(xi, 1)),
                    _mm256_cvtepi32_pd(_mm256_castsi256_si128(yi)),
                    _mm256_cvtepi32_pd(_mm256_extracti128_si256(yi, 1)), _mm256_cvtepi32_ps(xi),
                    _mm256_cvtepi32_ps(yi), o + 3 * l, g + l);
      }
      for (std::size_t l = 0; l < m; ++l) {
        const std::size_t i = static_cast<std::size_t>(pixels[b0 + l]);
        for (int c = 0; c < 3; ++c) out[3 * i + c] = o[3 * l + c];
        if (kGap) gap[i] = g[l];
      }
    }
  }
};

}  // namespace

void rayRayRunAvx2(const TriangulationKernelParams& p, std::size_t first, std::size_t n,
                   const float* col, const float* row, float* out, float* gap) {
  const Kernel k(p);
  const std::size_t W = static_cast<std::size_t>(p.width);
  if (gap)
    k.run<true>(first, n, col, row, p.cdx + first, p.cdy + first, W, out, gap);
  else
    k.run<false>(first, n, col, row, p.cdx + first, p.cdy + first, W, out, nullptr);
}

void rayRayListedAvx2(const TriangulationKernelParams& p, const std::int32_t* pixels,
                      std::size_t count, const float* col, const float* row, float* out,
                      float* gap) {
  const Kernel k(p);
  if (gap)
    k.listed<true>(pixels, count, col, row, p.cdx, p.cdy, p.width, out, gap);
  else
    k.listed<false>(pixels, count, col, row, p.cdx, p.cdy, p.width, out, nullptr);
}

}  // namespace procam::vision::detail

#endif  // PROCAM_TRIANGULATION_AVX2
