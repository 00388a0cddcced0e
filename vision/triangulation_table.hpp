#pragma once
// The triangulation lookup table of the 1998 office-of-the-future system, done exactly: everything
// that depends only on the camera pixel is computed once (the undistorted camera ray r and its
// direction a = R r in the projector frame), so a decoded projector coordinate becomes a point in
// a few multiply-adds and one division:
//   ray-plane (columns): t = (x T_z - T_x) / (a_x - x a_z), X = t r, with x the undistorted
//   normalised projector column (rows alike with y);
//   ray-ray:  u = a x q, t = ((q x T) . u) / (u . u), gap = |T . u| / |u|, q = (x, y, 1).
// Projector distortion is removed with vector arithmetic and a small grid that stays in cache:
// one fixed-point step of the inverse lens model, plus a bilinear residual (see
// buildProjectorGrid), within 1e-8 of the exact inverse where the lens allows a grid of at least
// one pixel a cell. A single decoded axis under projector distortion is solved by Newton's method
// on the depth along the camera ray, with the lens model's analytic gradient (three or four
// steps from the pinhole plane), and no grid.
#include <cstddef>
#include <cstdint>
#include <expected>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/camera_model.hpp"
#include "vision/triangulation.hpp"

namespace procam::vision {

namespace detail {
struct TriangulationKernelParams;
}

// Which ray-ray (kBoth) kernel a table runs. kAuto: the environment variable
// PROCAM_TRIANGULATION_KERNEL (generic, avx2 or auto) when set, else AVX2+FMA where this build
// has that kernel (x86-64) and the CPU has both extensions, else generic. kGeneric is OpenCV's
// universal intrinsics (SSE2, NEON; scalar elsewhere) and the reference; kAvx2 eight float / four
// double lanes with FMA (vision/triangulation_avx2.cpp). The two agree to a few parts in 10^7 of
// the distance; each gives the same bits in full and sparse updates. Single-axis triangulation has
// one implementation.
enum class TriangulationKernel { kAuto, kGeneric, kAvx2 };
const char* triangulationKernelName(TriangulationKernel k);
// kAuto resolved as described above; an error naming the variable or the missing support when the
// environment variable is unknown or avx2 is asked for where there is none.
std::expected<TriangulationKernel, std::string> resolveTriangulationKernel(
    TriangulationKernel requested);

class TriangulationTable {
 public:
  // The rig's camera size gives the table size; the projector size (rig.projector.size) bounds the
  // projector coordinates accepted (coordinates outside it give NaN).
  static std::expected<TriangulationTable, std::string> build(
      const ProCamRig& rig, TriangulationKernel kernel = TriangulationKernel::kAuto);

  // Full organised update. col/row: CV_32F maps of the camera size (NaN invalid); the one an axis
  // does not use may be empty. points: CV_32FC3 (X, Y, Z in the camera frame, NaN invalid),
  // allocated here. gap (optional, ray-ray only): CV_32F ray gap in mm.
  std::expected<void, std::string> triangulate(const cv::Mat& col, const cv::Mat& row,
                                               TriangulationAxis axis, cv::Mat& points,
                                               cv::Mat* gap = nullptr) const;
  // Sparse update: recomputes only the listed pixels (index y * width + x) of an existing output
  // (as made by triangulate(); same sizes), leaving the others untouched; the results are the
  // same bits a full update gives. Any order is accepted; a list in image order (as a scan of the
  // changed-pixel mask makes it) is used as it is, any other is bucketed by row first.
  std::expected<void, std::string> update(const cv::Mat& col, const cv::Mat& row,
                                          std::span<const std::int32_t> pixels,
                                          TriangulationAxis axis, cv::Mat& points,
                                          cv::Mat* gap = nullptr) const;

  // One pixel, for callers outside the map loop. NaN point when invalid.
  cv::Vec3f point(int x, int y, float col, float row, TriangulationAxis axis,
                  float* gap = nullptr) const;

  cv::Size cameraSize() const { return cam_size_; }
  cv::Size projectorSize() const { return proj_size_; }
  // Cells of the projector undistortion grid (1x1 without projector distortion).
  cv::Size projectorGridCells() const { return {grid_nx_, grid_ny_}; }
  // The ray-ray kernel this table runs (never kAuto).
  TriangulationKernel kernel() const { return kernel_; }

 private:
  TriangulationTable() = default;
  std::expected<void, std::string> checkInputs(const cv::Mat& col, const cv::Mat& row,
                                               TriangulationAxis axis) const;
  // Ray-ray for the `n` consecutive camera pixels from `first`; col/row/out/gap point at the
  // first one's entries. Two passes: projector undistortion (vectorised table loads) into q, then
  // the ray arithmetic in double vectors. qbuf holds 2 n doubles.
  void runBoth(std::size_t first, std::size_t n, const float* col, const float* row, cv::Vec3f* out,
               float* gap, double* qbuf) const;
  // Ray-ray for listed pixels (indices into the whole maps), bit for bit as runBoth() computes
  // them: packed into short batches, run through the same kernels, scattered back.
  void runBothListed(std::span<const std::int32_t> pixels, const float* col, const float* row,
                     cv::Vec3f* out, float* gap) const;
  // Distorted projector pixels -> undistorted normalised coordinates (NaN outside the image).
  void projectorPoints(std::size_t n, const float* col, const float* row, double* qx,
                       double* qy) const;
  // The list in image-row order (stable within a row).
  std::vector<std::int32_t> sortedByRow(std::span<const std::int32_t> pixels) const;
  cv::Vec3f pixel(std::size_t i, float col, float row, TriangulationAxis axis, float* gap) const;
  // Ray-plane for the camera ray (rx, ry, 1) and a decoded column (cols) or row; NaN invalid.
  cv::Vec3f rayPlane(double rx, double ry, float decoded, bool cols) const;
  // The same for n <= 8 pixels side by side (bit for bit what rayPlane gives each).
  void rayPlaneLanes(std::size_t n, const double* rx, const double* ry, const float* decoded,
                     bool cols, cv::Vec3f* out) const;
  // Undistorted normalised projector point of a distorted projector pixel; false outside.
  bool undistortProjector(double px, double py, double& xn, double& yn) const;
  // Fills the projector grid; false where the lens model does not invert.
  bool buildProjectorGrid(const CameraModel& projector);
  void cameraRay(std::size_t i, double& rx, double& ry) const;
  // The table as the instruction-set-specific kernels read it (pointers into this object).
  detail::TriangulationKernelParams kernelParams() const;

  TriangulationKernel kernel_ = TriangulationKernel::kGeneric;

  cv::Size cam_size_, proj_size_;
  // Everything is kept as a linear part (from the intrinsics, in double) plus a small float
  // correction per pixel: float alone would round the normalised coordinates to ~3e-8, which is
  // ~0.01 mm at 5 m; the corrections are below 0.1, so their rounding is ~1e-9.
  std::vector<float> cdx_, cdy_;  // camera: undistorted ray minus (x - cx) / fx, (y - cy) / fy
  double cfx_ = 1, cfy_ = 1, ccx_ = 0, ccy_ = 0;
  cv::Matx33d R_ = cv::Matx33d::eye();
  cv::Vec3d T_{0, 0, 0};
  double pfx_ = 1, pfy_ = 1, pcx_ = 0, pcy_ = 0;  // projector intrinsics
  bool proj_distorted_ = false;
  // Projector undistortion q = l - c(l) + e(p) (see buildProjectorGrid): the residual e on a
  // coarse grid of (grid_nx_ + 1) x (grid_ny_ + 1) nodes over the projector image, grid_u* cells
  // a pixel. A few hundred KB where a per-pixel table (25 MB for 2048x1536) streamed from memory
  // on every pass.
  int grid_nx_ = 1, grid_ny_ = 1;
  float grid_ux_ = 1, grid_uy_ = 1;
  std::vector<cv::Vec2f> proj_grid_;
  CameraModel projector_;  // for the forward distortion in single-axis steps
};

}  // namespace procam::vision
