#pragma once
// Internal to the triangulation table: the plain-data description of a table that its
// instruction-set-specific ray-ray kernels read, and those kernels' entry points.
//
// The AVX2 kernel's source file is compiled with -mavx2 -mfma. Any inline function it shared with
// the rest of the program (an OpenCV or standard-library template, say) could be emitted there with
// AVX2 encodings, and the linker may keep that copy for every caller, which would then fault on a
// CPU without AVX2. So this header includes nothing but <cstddef> and <cstdint>, and the kernel
// includes nothing but this header and <immintrin.h>.
#include <cstddef>
#include <cstdint>

namespace procam::vision::detail {

struct TriangulationKernelParams {
  // Camera: pixel (x, y) has the ray ((x - ccx) * ifx + cdx[i], (y - ccy) * ify + cdy[i], 1).
  double ccx, ccy, ifx, ify;
  const float* cdx;  // whole-map corrections, index y * width + x
  const float* cdy;
  int width;
  // Camera to projector: X_p = R X + T (R row-major).
  double R[9], T[3];
  // Projector: decoded pixels accepted in [0, maxx] x [0, maxy]; the linear normalised point is
  // (p - pc) * ipf in double.
  float maxx, maxy;
  double pcx, pcy, ipfx, ipfy;
  // Projector distortion (TriangulationTable::buildProjectorGrid): the displacement coefficients
  // (a = k1..k3 minus k4..k6, tp = 2 p) and the residual grid of (grid_nx + 1) x (grid_ny + 1)
  // nodes of (ex, ey), grid_ux/grid_uy cells a pixel. distorted false: none of it is read.
  bool distorted;
  float a1, a2, a3, k4, k5, k6, tp1, tp2, p1, p2;
  const float* grid;
  int grid_nx, grid_ny;
  float grid_ux, grid_uy;
};

// Whether this build carries the AVX2+FMA kernel and the CPU running it has both extensions.
bool avx2KernelAvailable();

// Ray-ray for the n consecutive pixels from index `first` (they may span image rows). col, row,
// out (x, y, z per pixel) and gap (optional) point at the first pixel's entries. Only call when
// avx2KernelAvailable() (defined only where PROCAM_TRIANGULATION_AVX2 is 1, see
// vision/CMakeLists.txt).
void rayRayRunAvx2(const TriangulationKernelParams& p, std::size_t first, std::size_t n,
                   const float* col, const float* row, float* out, float* gap);

// Ray-ray for listed pixels (indices into the whole maps, any order, repeats allowed), writing
// each one's entries of the whole-map out and gap; the same bits rayRayRunAvx2 gives the pixel.
void rayRayListedAvx2(const TriangulationKernelParams& p, const std::int32_t* pixels,
                      std::size_t count, const float* col, const float* row, float* out,
                      float* gap);

}  // namespace procam::vision::detail
