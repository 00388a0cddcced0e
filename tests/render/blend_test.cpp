// Blend masks on the Figure 7 geometry with three overlapping projectors. For every pixel of every
// projector, the CPU finds its surface point X by ray casting, which other projectors light X
// (ray-cast visibility, projection through their models) and their edge weights there (bilinear,
// as the GPU reads them); alpha_i from the GPU plus the others' alphas w_j(X) / sum w(X) must add
// to one within 1/255 (points within a pixel of another projector's shadow boundary excepted, see
// nearDepthJump). Alpha between neighbouring pixels of one surface may change no faster than the
// ramps allow. Each footprint's edge weights must match a ray-cast footprint within a pixel, so
// false edges (creases or cracks taken for occlusions) fail even though the normalisation would
// still sum to one over them. PROCAM_RENDER_TEST_DUMP=DIR writes the masks, the weights, the
// reference weights and a map of failing pixels (red).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/render/render_test_support.hpp"

namespace procam::render::test {
namespace {

double bilinear(const cv::Mat& m, double x, double y) {
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  auto at = [&](int xx, int yy) {
    return static_cast<double>(
        m.at<float>(std::clamp(yy, 0, m.rows - 1), std::clamp(xx, 0, m.cols - 1)));
  };
  const double fx = x - x0, fy = y - y0;
  return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
         fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

// Whether the surface seen by view j jumps in depth between pixel position p and a neighbour
// one pixel away: the ray cast is marched in 1/16 pixel steps and a jump is a change in hit
// distance over one step of more than 2 mm plus 4 times the previous step's change. Along one
// face the distance changes smoothly, across a crease (the board's foot on the desk, the desk
// meeting the wall) its rate changes but not its value; behind an occluder's silhouette it jumps
// by the gap (at least the 10 mm between the board's top and the wall here). `behind_only`:
// only jumps to a nearer surface count (p is just behind a silhouette, where j's light on p's
// face stops), else jumps either way. Directions: the 4 or the 8 neighbours.
bool nearDepthJump(const RayCaster& caster, const PinholeView& vj, const glm::dvec2& p,
                   bool behind_only, bool diagonals) {
  const glm::dvec3 cj = vj.centreInWorld();
  constexpr int kSteps = 16;
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) {
      if ((du == 0 && dv == 0) || (!diagonals && du != 0 && dv != 0)) continue;
      double prev = -1, prev_change = 0;
      for (int k = 0; k <= kSteps; ++k) {
        const double f = double(k) / kSteps;
        const glm::dvec3 d = glm::normalize(rayThrough(vj, p.x + f * du, p.y + f * dv));
        const auto h = caster.cast(cj, d);
        if (!h) break;  // the surface ends: an edge of its own kind, not a depth jump
        if (prev >= 0) {
          const double change = h->t - prev;
          if (std::abs(change) > 2.0 + 4.0 * std::abs(prev_change) && (!behind_only || change < 0))
            return true;
          prev_change = change;
        }
        prev = h->t;
      }
    }
  return false;
}

TEST(Blend, AlphasSumToOneAndRampSmoothly) {
  std::string why;
  EglContext* ctx = sharedContext(&why);
  if (ctx == nullptr) GTEST_SKIP() << "no EGL: " << why;
  const Mesh surface = figure7(4);
  // The same size under AddressSanitizer: at half the size the 10 mm gap between the board's top
  // and the wall is under a texel of the depth maps and the footprints' occlusion edges change
  // (the checks fail there). The sanitizer build is kept fast by the ray caster's hierarchy and
  // by compiling the CPU reference with -O2 (render.cmake).
  const cv::Size size(240, 180);
  std::vector<ProjectorSetup> setups = {projectorAt({-900, 1900, 1600}, {-350, 300, 150}, size, 50),
                                        projectorAt({0, 2000, 1700}, {0, 350, 150}, size, 50),
                                        projectorAt({900, 1900, 1600}, {350, 300, 150}, size, 50)};
  RendererOptions opt;
  opt.eye_size = {64, 48};
  opt.blend.ramp_px = 24;
  auto r = Renderer::create(*ctx, setups, opt);
  ASSERT_TRUE(r.has_value()) << (r ? "" : r.error());
  ASSERT_TRUE((*r)->setSurface(surface).has_value());
  const Renderer& ren = **r;
  const int n = ren.projectorCount();
  std::vector<cv::Mat> alpha, weight;
  std::vector<PinholeView> views;
  for (int i = 0; i < n; ++i) {
    alpha.push_back(ren.blendAlpha(i));
    weight.push_back(ren.blendWeight(i));
    views.push_back(ren.idealView(i));
    if (const char* dump = std::getenv("PROCAM_RENDER_TEST_DUMP"))
      cv::imwrite(std::string(dump) + "/blend_" + std::to_string(i) + ".png", ren.blendMask16(i));
  }
  const RayCaster caster(surface);
  // Each footprint's edge weights against a ray-cast reference: outside = no surface, the image
  // border, or a surface point just behind an occluder's silhouette (within a pixel of where its
  // own face is occluded from this projector). A false footprint edge (a crease taken for an
  // occlusion, a crack) leaves a hole in the weights, dark in the mask, that the sum check cannot
  // see (the normalisation uses the same weights); a missed one leaves light on a shadow's edge.
  double worst_weight = 0;
  long weight_over = 0;
  const double kWeightLimit = 1.5 / opt.blend.ramp_px;
  for (int i = 0; i < n; ++i) {
    const PinholeView& vi = views[static_cast<std::size_t>(i)];
    const glm::dvec3 ci = vi.centreInWorld();
    cv::Mat inside(vi.height + 2, vi.width + 2, CV_8U, cv::Scalar(0));
    for (int v = 0; v < vi.height; ++v)
      for (int u = 0; u < vi.width; ++u) {
        auto hit = caster.cast(ci, rayThrough(vi, u, v));
        const bool in = hit && !nearDepthJump(caster, vi, {u, v}, true, false);
        inside.at<std::uint8_t>(v + 1, u + 1) = in ? 255 : 0;
      }
    cv::Mat dist;
    cv::distanceTransform(inside, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    const cv::Mat& w = weight[static_cast<std::size_t>(i)];
    if (const char* dump = std::getenv("PROCAM_RENDER_TEST_DUMP")) {
      cv::Mat ref8;
      cv::Mat(cv::min(dist * (1.0 / opt.blend.ramp_px), 1.0)).convertTo(ref8, CV_8U, 255);
      cv::imwrite(std::string(dump) + "/blend_weight_ref_" + std::to_string(i) + ".png", ref8);
    }
    for (int v = 0; v < vi.height; ++v)
      for (int u = 0; u < vi.width; ++u) {
        const double ref = std::min(1.0, dist.at<float>(v + 1, u + 1) / opt.blend.ramp_px);
        const double d = std::abs(w.at<float>(v, u) - ref);
        worst_weight = std::max(worst_weight, d);
        // docs/rendering.md: within one pixel (the reference's band behind a silhouette is up to
        // a pixel wider than the depth map's; measured exactly one, 1 / ramp), held at 1.5 pixels.
        if (d > kWeightLimit && weight_over++ < 5)
          ADD_FAILURE() << "projector " << i << " pixel " << u << "," << v << ": edge weight "
                        << w.at<float>(v, u) << ", ray cast reference " << ref;
      }
  }
  std::printf("blend: edge weights vs ray-cast footprints: worst difference %.4f (limit %.4f)\n",
              worst_weight, kWeightLimit);
  EXPECT_EQ(weight_over, 0);
  long overlap = 0, checked = 0, bad = 0, boundary = 0, ramp_pairs = 0, thin_pairs = 0;
  double worst_sum = 0, worst_step = 0, worst_thin = 0;
  for (int i = 0; i < n; ++i) {
    const PinholeView& vi = views[static_cast<std::size_t>(i)];
    const glm::dvec3 ci = vi.centreInWorld();
    cv::Mat plane(vi.height, vi.width, CV_32S, cv::Scalar(-1));
    cv::Mat sum_w(vi.height, vi.width, CV_64F, cv::Scalar(0));  // sum_j w_j(X), the normaliser
    cv::Mat failures(vi.height, vi.width, CV_8UC3, cv::Scalar(0, 0, 0));
    for (int v = 0; v < vi.height; ++v)
      for (int u = 0; u < vi.width; ++u) {
        auto hit = caster.cast(ci, rayThrough(vi, u, v));
        if (!hit) continue;
        plane.at<int>(v, u) = hit->triangle / 32;  // desk, wall, board: 32 triangles each
        const double own = weight[static_cast<std::size_t>(i)].at<float>(v, u);
        double total = own;
        int covering = 1;
        bool at_shadow_boundary = false;
        for (int j = 0; j < n; ++j) {
          if (j == i) continue;
          const PinholeView& vj = views[static_cast<std::size_t>(j)];
          const glm::dvec2 p = vj.pixelOf(hit->point);
          if (!(p.x >= -0.5 && p.y >= -0.5 && p.x <= vj.width - 0.5 && p.y <= vj.height - 0.5))
            continue;
          at_shadow_boundary = at_shadow_boundary || nearDepthJump(caster, vj, p, false, true);
          if (!caster.visible(vj.centreInWorld(), hit->point)) continue;
          const double w = bilinear(weight[static_cast<std::size_t>(j)], p.x, p.y);
          total += w;
          covering += w > 0;
        }
        sum_w.at<double>(v, u) = total;
        if (own <= 0) continue;
        // Within a pixel of a shadow boundary of another projector j (X is within one of j's
        // pixels of a depth jump in j's view, either side of it) the GPU's depth map and the ray
        // cast may disagree on whether j sees X: a depth map samples the surface once per texel,
        // the ray cast is exact. Those points are left out of the sum check, by the same geometric
        // rule for every projector (nearDepthJump), and counted.
        if (at_shadow_boundary) {
          ++boundary;
          continue;
        }
        const double gpu = alpha[static_cast<std::size_t>(i)].at<float>(v, u);
        const double sum = gpu + (total - own) / total;
        ++checked;
        if (covering > 1) ++overlap;
        worst_sum = std::max(worst_sum, std::abs(sum - 1.0));
        if (std::abs(sum - 1.0) > 1.0 / 255) {
          failures.at<cv::Vec3b>(v, u) = cv::Vec3b(0, 0, 255);
          if (bad++ < 5)
            ADD_FAILURE() << "projector " << i << " pixel " << u << "," << v << " covered by "
                          << covering << ": alphas sum to " << sum;
        } else {
          failures.at<cv::Vec3b>(v, u) = cv::Vec3b::all(static_cast<uchar>(200 * gpu));
        }
      }
    if (const char* dump = std::getenv("PROCAM_RENDER_TEST_DUMP")) {
      cv::imwrite(std::string(dump) + "/blend_check_" + std::to_string(i) + ".png", failures);
      cv::Mat w8;
      weight[static_cast<std::size_t>(i)].convertTo(w8, CV_8U, 255);
      cv::imwrite(std::string(dump) + "/blend_weight_" + std::to_string(i) + ".png", w8);
    }
    // In an overlap alpha_i = w_i / S with S = sum_j w_j and |dw_j| <= 1/ramp per pixel for every
    // projector (the others' pixels are about this one's size here, hence a factor 2), so
    // |d alpha_i| = |dw_i (S - w_i) - w_i sum_{j != i} dw_j| / S^2 <= 2 / (ramp S). Where S >= 1
    // (away from the edges of the footprints' union) that is the 2 / ramp limit; where S < 1 the
    // ramps of several projectors end close together (a corner where one footprint's edge
    // crosses another's: alpha must go from 1 where only one projector lights the surface to 0
    // at its own edge inside the other's footprint), and the same bound 2 / (ramp S) is checked.
    const cv::Mat& a = alpha[static_cast<std::size_t>(i)];
    for (int v = 0; v + 1 < vi.height; ++v)
      for (int u = 0; u + 1 < vi.width; ++u) {
        const int t = plane.at<int>(v, u);
        if (t < 0 || a.at<float>(v, u) <= 0) continue;
        for (auto [du, dv] : {std::pair{1, 0}, std::pair{0, 1}}) {
          if (plane.at<int>(v + dv, u + du) != t || a.at<float>(v + dv, u + du) <= 0) continue;
          const double step = std::abs(double(a.at<float>(v + dv, u + du)) - a.at<float>(v, u));
          const double s = std::min(sum_w.at<double>(v, u), sum_w.at<double>(v + dv, u + du));
          if (s >= 1) {
            ++ramp_pairs;
            worst_step = std::max(worst_step, step);
          } else {
            ++thin_pairs;
            worst_thin = std::max(worst_thin, step * s);
          }
        }
      }
  }
  const double boundary_fraction =
      static_cast<double>(boundary) / static_cast<double>(checked + boundary);
  std::printf(
      "blend: %ld pixels checked, %ld in overlaps, %ld at shadow boundaries left out (%.2f %% of "
      "the lit pixels); worst "
      "|sum - 1| = %.5f (limit %.5f), %ld over; worst step %.4f over %ld pairs with sum w >= 1 "
      "(limit %.4f, ramp %.0f px); worst step * sum w %.4f over %ld pairs with sum w < 1 "
      "(limit %.4f)\n",
      checked, overlap, boundary, 100.0 * boundary_fraction, worst_sum, 1.0 / 255, bad, worst_step,
      ramp_pairs, 2.0 / opt.blend.ramp_px, opt.blend.ramp_px, worst_thin, thin_pairs,
      2.0 / opt.blend.ramp_px);
  EXPECT_GT(overlap, checked / 10) << "the projectors must overlap for this test to mean anything";
  // Shadow boundaries are lines (here the shadows of the board's three free edges in two other
  // projectors, a band of about 3 pixels each): docs/rendering.md's 1.7 % of the lit pixels, held
  // at 1.5 times (2.55 %); more would mean the rule swallows more than the depth maps' resolution
  // explains, and hides that many pixels from the sum check.
  EXPECT_LT(boundary_fraction, 1.5 * 0.017);
  EXPECT_EQ(bad, 0);
  EXPECT_LT(worst_step, 2.0 / opt.blend.ramp_px);
  EXPECT_LT(worst_thin, 2.0 / opt.blend.ramp_px);
}

}  // namespace
}  // namespace procam::render::test
