#pragma once
// Shared by the render tests: one EGL context per test binary, the geometry of the test scenes
// (planes, a two-plane corner, the seed's Figure 7: a board leaning on a wall on a desk), a CPU
// ray caster through the same device models (the reference the GPU passes are checked against),
// and sRGB/bilinear helpers.
#include <optional>
#include <vector>

#include <glm/glm.hpp>
#include <opencv2/core.hpp>

#include "render/egl_context.hpp"
#include "render/mesh.hpp"
#include "render/pinhole_view.hpp"
#include "render/renderer.hpp"

namespace procam::render::test {

// The process's context; nullptr (and the reason in `why`) only when EGL cannot start at all.
EglContext* sharedContext(std::string* why = nullptr);

// A rectangle from corner `origin` along `u` and `v`, split into n x n quads (two triangles
// each), uv = (s, t) across it.
Mesh quad(const glm::dvec3& origin, const glm::dvec3& u, const glm::dvec3& v, int n);
// Two planes meeting at a right angle along x (a floor y = 0 for z in [0, depth] and a wall z = 0
// for y in [0, height]), both x in [-half_width, half_width]. World y is up.
Mesh corner(double half_width, double depth, double height, int n);
// Figure 7 of Raskar et al. 1998: a desk (y = 0), the wall behind it (z = 0) and a board whose
// foot stands on the desk and whose top leans on the wall. Millimetres.
Mesh figure7(int n);
// A smooth test picture (gradients and low-frequency waves, no hard edges), 8-bit BGR.
cv::Mat smoothPicture(cv::Size size, int seed);

// A pinhole projector near the ceiling looking at `target`.
ProjectorSetup projectorAt(const glm::dvec3& position, const glm::dvec3& target, cv::Size size,
                           double horizontal_fov_deg);
PinholeView eyeAt(const glm::dvec3& position, const glm::dvec3& target, cv::Size size,
                  double horizontal_fov_deg);

struct Hit {
  double t = 0;
  glm::dvec3 point{0};
  int triangle = -1;
};

// Exact ray casting over a bounding-volume hierarchy (median splits, axis-aligned boxes), so the
// reference stays affordable under the sanitizers' slow-down; `Hit::triangle` is the index in the
// mesh's own order.
class RayCaster {
 public:
  explicit RayCaster(const Mesh& mesh);
  // Nearest hit with t > 0 along origin + t * dir (Moller-Trumbore 1997).
  std::optional<Hit> cast(const glm::dvec3& origin, const glm::dvec3& dir) const;
  // True when nothing lies between `from` and `point` (point itself on the mesh).
  bool visible(const glm::dvec3& from, const glm::dvec3& point) const;

 private:
  struct Node {
    glm::dvec3 lo, hi;
    int first = 0, count = 0;  // leaf: triangles order_[first, first + count)
    int left = -1, right = -1;
  };
  int build(int first, int count);
  std::vector<glm::dvec3> a_, e1_, e2_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

// True in builds with AddressSanitizer (make asan, a Debug build 20-50 times slower than
// RelWithDebInfo here): tests shrink their images there, the checks stay the same.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif

// kSanitized, or PROCAM_RENDER_TEST_SMALL set in the environment (to try the sanitizer sizes in
// an ordinary build).
bool smallTestSizes();

// World ray through an undistorted pixel of a view.
glm::dvec3 rayThrough(const PinholeView& view, double u, double v);

double srgbToLinear(double encoded01);
double linearToSrgb(double linear01);
// Bilinear sample of channel c of an 8-bit image at pixel (x, y), in linear light when srgb.
double sampleBilinear(const cv::Mat& image, double x, double y, int c, bool srgb);

}  // namespace procam::render::test
