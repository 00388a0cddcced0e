#pragma once
// Pass 1: what the viewer should see. A scene mesh drawn from the eye (sRGB colour, linear-light
// shading), and the display surface's depth from the eye (pass 2 gives no imagery to surface
// points the eye cannot see). Also draws a mesh's depth from any view (projector footprints).
#include <expected>
#include <string>

#include "render/gl_program.hpp"
#include "render/gl_texture.hpp"
#include "render/gpu_mesh.hpp"
#include "render/pinhole_view.hpp"

namespace procam::render {

struct SceneShading {
  // Headlight diffuse shading from the eye (ambient + (1-ambient) |n.l|); off: unlit colours, as
  // for the desktop plane and images that carry their own lighting.
  bool lit = true;
  float ambient = 0.25f;
  glm::vec3 background{0, 0, 0};  // linear light behind the scene
};

class ScenePass {
 public:
  static std::expected<ScenePass, std::string> create();

  // Colour into target.color (SRGB8_ALPHA8, alpha 1 where the scene is), depth into target.depth.
  void drawScene(const GpuMesh& scene, const PinholeView& view, const SceneShading& shading,
                 const RenderTarget& target, cv::Rect viewport) const;
  // Depth of `mesh` from `view`; where the target has colour, it receives the eye-space depth as a
  // 24-bit fraction of far_z in R, G, B and alpha 1 (read back to find footprints and edges).
  void drawDepth(const GpuMesh& mesh, const PinholeView& view, const RenderTarget& target) const;

 private:
  GlProgram scene_, depth_;
};

// Eye-space depth per pixel from drawDepth's colour (NaN where nothing was drawn).
cv::Mat decodeDepth(const cv::Mat& rgba, double far_z);

}  // namespace procam::render
