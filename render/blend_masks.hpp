#pragma once
// Blend masks for overlapping projectors (Raskar et al. 1998 sec. 3.3; Raskar, Brown et al.,
// "Multi-projector displays using camera-based registration", 1999): each projector pixel gets a
// weight that ramps from 0 at the edge of that projector's footprint on the surface to 1 at
// `ramp_px` pixels inside it; a surface point's alpha in projector i is w_i / sum_j w_j over the
// projectors j that light that point (seen from j: a shadow-map test against j's surface depth).
// The alphas at every lit surface point therefore sum to one, and change no faster than the ramps.
//
// Footprint edges are the image border, where the surface ends, and depth discontinuities: a
// surface point just behind an occluder's silhouette is where this projector's light stops on
// that surface (its shadow begins), so the ramp starts there too and another projector covering
// the shadow takes over smoothly.
//
// Masks are in linear light (a fraction of the light at that pixel): the composite multiplies
// linear colour by alpha before undoing the projector's response. Weights are computed on the CPU
// (a distance transform of the footprint, once per geometry change), the normalisation on the GPU
// with every projector's weights and depth.
#include <expected>
#include <string>
#include <vector>

#include "render/gl_program.hpp"
#include "render/gl_texture.hpp"
#include "render/gpu_mesh.hpp"
#include "render/pinhole_view.hpp"
#include "render/scene_pass.hpp"

namespace procam::render {

struct BlendOptions {
  double ramp_px = 64;  // width of the edge ramp in projector pixels
  // An occlusion edge: a neighbour nearer by more than this fraction of the depth beyond what the
  // surface on either side explains (its slope continued, or a crease between the two pixels).
  double depth_jump = 0.003;
};

struct BlendMask {
  RenderTarget alpha_target;  // RGBA8: 16-bit alpha, high byte in R, low byte in G (ideal canvas)
  cv::Mat alpha;              // CV_32F in [0, 1], ideal canvas
  cv::Mat weight;             // CV_32F edge weight w_i in [0, 1] (diagnostics)
  RenderTarget footprint;     // the surface's depth from this projector (visibility tests)
};

class BlendMaskBuilder {
 public:
  // A normalisation program for this many projectors (samplers cannot be indexed by loop
  // variables in GLSL ES 3.00, so the shader is generated with one block per projector).
  static std::expected<BlendMaskBuilder, std::string> create(int projectors);

  std::expected<std::vector<BlendMask>, std::string> compute(const ScenePass& depth_pass,
                                                             const GpuMesh& surface,
                                                             const std::vector<PinholeView>& views,
                                                             const BlendOptions& options) const;

  int projectors() const { return projectors_; }

 private:
  int projectors_ = 0;
  GlProgram program_;
};

// Edge weights of one footprint from its eye-space depth map (NaN = no surface): distance to the
// nearest edge pixel over `ramp_px`, clipped to 1.
cv::Mat footprintWeights(const cv::Mat& depth, const BlendOptions& options);
// 16-bit alpha from the RGBA8 encoding the normalisation pass writes.
cv::Mat decodeAlpha16(const cv::Mat& rgba);

}  // namespace procam::render
