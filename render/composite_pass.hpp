#pragma once
// The last per-projector pass: device pixel -> lens warp -> ideal pass-2 colour (linear light) x
// blend alpha x photometric attenuation -> the projector's inverse response -> drive level. Its
// output (RGBA8, drive levels) is what a video-mode projector shows, and what the bit-plane packer
// quantises.
#include <expected>
#include <string>

#include "render/gl_program.hpp"
#include "render/gl_texture.hpp"
#include "render/lens_warp.hpp"
#include "render/projector_response.hpp"

namespace procam::render {

// What the composite needs of one projector, uploaded once per calibration / blend update.
struct CompositeInputs {
  cv::Size device_size;
  int margin_px = 0;
  Texture2D warp;         // RG32F ideal-canvas positions; absent for an identity warp
  Texture2D mask;         // RGBA8 16-bit alpha (BlendMask::alpha_target.color); absent: alpha 1
  Texture2D attenuation;  // R8 gain in the ideal canvas; absent: 1
  Texture2D inverse_lut;  // R32F (n x 1): drive at light i/(n-1)

  static std::expected<CompositeInputs, std::string> make(cv::Size device_size,
                                                          const LensWarp& warp,
                                                          const ProjectorResponse& response);
};

class CompositePass {
 public:
  static std::expected<CompositePass, std::string> create();
  // ideal: pass 2's colour (sRGB); mask: the blend alpha target's colour (or none).
  void draw(const CompositeInputs& in, const Texture2D& ideal, const Texture2D* mask,
            const RenderTarget& out, cv::Rect viewport) const;

 private:
  GlProgram program_;
  GlVertexArray vao_;
  Texture2D white_;
};

// Photometric attenuation from a reflectance map (Majumder-style: bring every point down to the
// darkest usable reflectance so the surface looks uniform): gain = clamp(floor / r, 0, 1), where r
// is relative reflectance in the ideal canvas (CV_32F, NaN = unknown: gain 1).
cv::Mat attenuationFromReflectance(const cv::Mat& reflectance, double floor_reflectance);

}  // namespace procam::render
