#pragma once
// Pass 2 (Raskar et al. 1998, "two-pass rendering"): the display surface drawn from one
// projector's ideal pinhole view; each surface point takes the desired image's colour where the
// eye sees that point (projective texture: its texture coordinate is its projection into the eye,
// divided per fragment so it is perspective-correct). Points the eye does not see (hidden behind
// other surface, or outside the eye's image) get black.
#include <expected>
#include <string>

#include "render/gl_program.hpp"
#include "render/gl_texture.hpp"
#include "render/gpu_mesh.hpp"
#include "render/pinhole_view.hpp"

namespace procam::render {

class ProjectivePass {
 public:
  static std::expected<ProjectivePass, std::string> create();

  // desired: pass 1's colour (sRGB); eye_depth: ScenePass::drawDepth colour of the surface from
  // the same eye (encoded eye-space depth).
  // Writes the target's colour (SRGB8_ALPHA8: desired colour; alpha 1 where lit) and depth.
  void draw(const GpuMesh& surface, const PinholeView& projector, const PinholeView& eye,
            const Texture2D& desired, const Texture2D& eye_depth, const RenderTarget& target) const;

 private:
  GlProgram program_;
};

}  // namespace procam::render
