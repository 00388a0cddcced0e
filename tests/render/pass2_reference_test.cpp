// Pass 2 against a CPU ray cast through the same models: for every projector pixel, the ray
// through its (ideal) pixel centre meets the surface at X; if the eye sees X, the projector should
// show the desired image's colour at the eye's projection of X (bilinear, in linear light). The
// GPU's pass-2 image must match within 2 grey levels on average, away from edges (edges of the
// surface, of the eye's view, and of occlusions, where one pixel straddles two surfaces).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/render/render_test_support.hpp"

namespace procam::render::test {
namespace {

struct Comparison {
  double mean_abs = 0;
  long compared = 0;
  long pixels = 0;
  long hidden = 0;        // interior pixels whose surface point the eye cannot see
  long hidden_black = 0;  // ... of which the GPU left black
};

Comparison compareWithRayCast(const Mesh& surface, const ProjectorSetup& projector,
                              const PinholeView& eye, const cv::Mat& picture) {
  EglContext* ctx = sharedContext();
  RendererOptions opt;
  opt.eye_size = eye.size();
  opt.shading.lit = false;
  auto r = Renderer::create(*ctx, {projector}, opt);
  EXPECT_TRUE(r.has_value()) << (r ? "" : r.error());
  if (!r) return {};
  Renderer& ren = **r;
  EXPECT_TRUE(ren.setSurface(surface).has_value());
  EXPECT_TRUE(ren.setScene(desktopPlane(picture, eye, 5000)).has_value());
  auto ok = ren.renderDesired(eye);
  EXPECT_TRUE(ok.has_value()) << (ok ? "" : ok.error());
  ok = ren.renderProjectors();
  EXPECT_TRUE(ok.has_value()) << (ok ? "" : ok.error());
  const cv::Mat desired = ren.desiredImage();  // BGR sRGB
  const cv::Mat gpu = ren.idealImage(0);       // RGBA sRGB
  const PinholeView& pv = ren.idealView(0);
  const RayCaster caster(surface);
  const glm::dvec3 proj_centre = pv.centreInWorld(), eye_centre = eye.centreInWorld();

  // Per pixel: -1 no surface / not seen, else the triangle's plane id; colour from the reference.
  const int W = pv.width, H = pv.height;
  cv::Mat label(H, W, CV_32S, cv::Scalar(-1));
  cv::Mat ref(H, W, CV_64FC3, cv::Scalar::all(0));
  cv::Mat near_eye_edge(H, W, CV_8U, cv::Scalar(0));
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      auto hit = caster.cast(proj_centre, rayThrough(pv, u, v));
      if (!hit) continue;
      if (!caster.visible(eye_centre, hit->point)) {
        label.at<int>(v, u) = -2;
        continue;
      }
      const glm::dvec2 e = eye.pixelOf(hit->point);
      if (!(e.x >= -0.5 && e.y >= -0.5 && e.x <= eye.width - 0.5 && e.y <= eye.height - 0.5))
        continue;
      // Which plane: the normal of the hit triangle, rounded (planes here are axis-aligned or the
      // board), so a change of label between neighbours marks a crease or an occlusion edge.
      const auto& a =
          surface.positions[surface.indices[3 * static_cast<std::size_t>(hit->triangle)]];
      const auto& b =
          surface.positions[surface.indices[3 * static_cast<std::size_t>(hit->triangle) + 1]];
      const auto& c =
          surface.positions[surface.indices[3 * static_cast<std::size_t>(hit->triangle) + 2]];
      const glm::dvec3 n = glm::normalize(glm::cross(glm::dvec3(b - a), glm::dvec3(c - a)));
      label.at<int>(v, u) =
          static_cast<int>(std::lround(std::abs(n.x) * 4) * 100 +
                           std::lround(std::abs(n.y) * 4) * 10 + std::lround(std::abs(n.z) * 4));
      near_eye_edge.at<uchar>(v, u) =
          e.x < 2 || e.y < 2 || e.x > eye.width - 3 || e.y > eye.height - 3;
      for (int ch = 0; ch < 3; ++ch)
        ref.at<cv::Vec3d>(v, u)[ch] =
            255.0 * linearToSrgb(sampleBilinear(desired, e.x, e.y, 2 - ch, true));  // RGB
    }
  Comparison out;
  double sum = 0;
  constexpr int kEdge = 2;
  for (int v = kEdge; v < H - kEdge; ++v)
    for (int u = kEdge; u < W - kEdge; ++u) {
      const int l = label.at<int>(v, u);
      if (l == -1 || near_eye_edge.at<uchar>(v, u)) continue;
      bool interior = true;
      for (int dv = -kEdge; dv <= kEdge && interior; ++dv)
        for (int du = -kEdge; du <= kEdge && interior; ++du)
          interior = label.at<int>(v + dv, u + du) == l;
      if (!interior) continue;
      const cv::Vec4b g = gpu.at<cv::Vec4b>(v, u);
      if (l == -2) {
        ++out.hidden;
        out.hidden_black += g[0] == 0 && g[1] == 0 && g[2] == 0;
        continue;
      }
      for (int ch = 0; ch < 3; ++ch) sum += std::abs(g[ch] - ref.at<cv::Vec3d>(v, u)[ch]);
      ++out.compared;
    }
  out.pixels = static_cast<long>(W) * H;
  if (const char* dump = std::getenv("PROCAM_RENDER_TEST_DUMP")) {
    // Debugging aid: the GPU image, the reference and the labels, side by side.
    cv::Mat ref8;
    ref.convertTo(ref8, CV_8UC3);
    cv::Mat gpu3;
    cv::cvtColor(gpu, gpu3, cv::COLOR_RGBA2RGB);
    cv::Mat both;
    cv::hconcat(gpu3, ref8, both);
    cv::cvtColor(both, both, cv::COLOR_RGB2BGR);
    static int n = 0;
    cv::imwrite(std::string(dump) + "/pass2_" + std::to_string(n) + ".png", both);
    cv::imwrite(std::string(dump) + "/desired_" + std::to_string(n++) + ".png", desired);
  }
  out.mean_abs = out.compared > 0 ? sum / (3.0 * out.compared) : 1e9;
  return out;
}

class Pass2Reference : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    if (sharedContext(&why) == nullptr) GTEST_SKIP() << "no EGL: " << why;
  }
};

TEST_F(Pass2Reference, ObliquePlane) {
  const Mesh wall = quad({-800, 0, 0}, {1600, 0, 0}, {0, 1200, 0}, 4);
  const ProjectorSetup proj = projectorAt({500, 1500, 1800}, {0, 600, 0}, {320, 240}, 50);
  const PinholeView eye = eyeAt({-300, 700, 1400}, {0, 600, 0}, {320, 240}, 60);
  const Comparison c = compareWithRayCast(wall, proj, eye, smoothPicture({320, 240}, 1));
  std::printf("oblique plane: mean |GPU - ray cast| = %.3f grey levels over %ld of %ld pixels\n",
              c.mean_abs, c.compared, c.pixels);
  EXPECT_GT(c.compared, c.pixels / 3);
  EXPECT_LT(c.mean_abs, 2.0);
}

TEST_F(Pass2Reference, TwoPlaneCorner) {
  const Mesh room = corner(900, 900, 1100, 3);
  const ProjectorSetup proj = projectorAt({-400, 1700, 1500}, {100, 200, 150}, {320, 240}, 60);
  const PinholeView eye = eyeAt({350, 600, 1600}, {0, 300, 200}, {320, 240}, 65);
  const Comparison c = compareWithRayCast(room, proj, eye, smoothPicture({320, 240}, 2));
  std::printf("corner: mean |GPU - ray cast| = %.3f grey levels over %ld of %ld pixels\n",
              c.mean_abs, c.compared, c.pixels);
  EXPECT_GT(c.compared, c.pixels / 3);
  EXPECT_LT(c.mean_abs, 2.0);
}

TEST_F(Pass2Reference, OcclusionFromTheEyeGivesBlack) {
  // Seen from the left, the Figure 7 board hides the wall just right of its right edge; the
  // projector, to the right, still reaches that wall. Those projector pixels must stay black.
  const Mesh scene = figure7(2);
  const ProjectorSetup proj = projectorAt({700, 1500, 1500}, {0, 300, 100}, {320, 240}, 60);
  const PinholeView eye = eyeAt({-700, 300, 1200}, {0, 300, 0}, {320, 240}, 70);
  const Comparison c = compareWithRayCast(scene, proj, eye, smoothPicture({320, 240}, 3));
  std::printf("figure 7 with occlusion: mean |GPU - ray cast| = %.3f over %ld of %ld pixels\n",
              c.mean_abs, c.compared, c.pixels);
  EXPECT_GT(c.compared, c.pixels / 4);
  EXPECT_LT(c.mean_abs, 2.0);
  std::printf("hidden from the eye: %ld pixels, %ld black\n", c.hidden, c.hidden_black);
  EXPECT_GT(c.hidden, c.pixels / 100);
  EXPECT_GE(c.hidden_black, c.hidden * 99 / 100);
}

}  // namespace
}  // namespace procam::render::test
