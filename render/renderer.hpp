#pragma once
// The display side of one unit, frame by frame: pass 1 (the desired image from the viewer's eye),
// pass 2 per projector (the surface from the projector, textured from the eye), composite (lens
// warp, blend alpha, attenuation, inverse response) and the bit-plane packing of each
// projector's frame into one scanout atlas in which the projectors are side-by-side viewports of
// one context.
//
// Per geometry change (a new surface mesh or projector calibration): setSurface() recomputes the
// blend masks. Per frame: renderFrame(eye, plan frame, frame number), then scanout reads atlas().
// Not thread-safe: call from the thread the EglContext is current on.
#include <cstdint>
#include <expected>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "render/bitplane_packer.hpp"
#include "render/blend_masks.hpp"
#include "render/composite_pass.hpp"
#include "render/egl_context.hpp"
#include "render/gpu_mesh.hpp"
#include "render/lens_warp.hpp"
#include "render/projective_pass.hpp"
#include "render/projector_response.hpp"
#include "render/scene_pass.hpp"
#include "render/stereo.hpp"
#include "sched/slot_plan.hpp"
#include "vision/camera_model.hpp"

namespace procam::render {

struct ProjectorSetup {
  std::string name;
  vision::CameraModel model;        // K, distortion, image size (required)
  vision::Pose world_to_projector;  // X_proj = R X_world + T
  ProjectorResponse response = ProjectorResponse::linear();
};

struct RendererOptions {
  cv::Size eye_size{1024, 768};
  SceneShading shading;
  BlendOptions blend;
  bool blend_enabled =
      true;  // false: every projector at full light (alpha 1), e.g. a single projector
};

class Renderer {
 public:
  // The context must outlive the renderer (its GL objects are deleted in that context).
  static std::expected<std::unique_ptr<Renderer>, std::string> create(
      const EglContext& context, std::vector<ProjectorSetup> projectors,
      const RendererOptions& options);
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // The display surface (world coordinates); recomputes the blend masks.
  std::expected<void, std::string> setSurface(const Mesh& surface);
  // Pass-1 content (a 3D scene, or desktopPlane() for an image).
  std::expected<void, std::string> setScene(const Mesh& scene);
  // Optional photometric attenuation of one projector (gain per ideal-canvas pixel, CV_32F).
  std::expected<void, std::string> setAttenuation(int projector, const cv::Mat& gain);
  // Code words for a projector's pattern planes (CV_32SC1 of the device size, bit p = pattern p).
  std::expected<void, std::string> setCodes(int projector, const cv::Mat& words);

  // Pass 1 from `eye` (an undistorted pinhole; lookAtView() makes one).
  std::expected<void, std::string> renderDesired(const PinholeView& eye);
  // Pass 2 and composite of every projector, from the last renderDesired().
  std::expected<void, std::string> renderProjectors();
  // Quantise and pack projector frames of `plan` (one slot list per projector) into the atlas.
  std::expected<void, std::string> pack(const sched::FramePlan& plan, std::int64_t frame);
  // All of the above for one frame.
  std::expected<void, std::string> renderFrame(const PinholeView& eye, const sched::FramePlan& plan,
                                               std::int64_t frame);
  // Stereo, frame-sequential (render/stereo.hpp): frame f is rendered for eyes.of(eyeOfFrame(f)).
  std::expected<void, std::string> renderStereoFrame(const StereoEyes& eyes,
                                                     const sched::FramePlan& plan,
                                                     std::int64_t frame);

  int projectorCount() const { return static_cast<int>(projectors_.size()); }
  const PinholeView& idealView(int projector) const;
  const PinholeView& eyeView() const { return eye_; }
  cv::Rect atlasViewport(int projector) const;
  const RenderTarget& atlas() const { return atlas_; }

  // Read-backs (blocking; for tools, tests and previews, not the real-time path).
  cv::Mat desiredImage() const;              // CV_8UC3 BGR, sRGB
  cv::Mat idealImage(int projector) const;   // CV_8UC4 RGBA, sRGB, pass 2 (alpha: lit)
  cv::Mat driveImage(int projector) const;   // CV_8UC3 BGR drive levels (composite)
  cv::Mat packedFrame(int projector) const;  // CV_8UC4 R, G, B bytes of the 24-bit frame
  cv::Mat blendAlpha(int projector) const;   // CV_32F ideal canvas (1 when blending is off)
  cv::Mat blendWeight(int projector) const;  // CV_32F edge weights w_i (empty without blending)
  cv::Mat blendMask16(int projector) const;  // CV_16U device pixels, 65535 = full light
  const PackedSlotTable* slotTable(int projector) const;

 private:
  struct Projector {
    ProjectorSetup setup;
    LensWarp warp;
    PinholeView ideal;
    CompositeInputs composite;
    RenderTarget pass2;  // ideal canvas, SRGB8_ALPHA8 + depth
    RenderTarget drive;  // device size, RGBA8
    std::optional<BlendMask> mask;
    Texture2D codes;
    std::optional<PackedSlotTable> table;
  };
  Renderer() = default;
  void fitDepth(PinholeView& view) const;

  RendererOptions options_;
  std::vector<Projector> projectors_;
  ScenePass scene_pass_;
  ProjectivePass projective_pass_;
  CompositePass composite_pass_;
  BitplanePacker packer_;
  std::optional<BlendMaskBuilder> blend_builder_;
  std::optional<GpuMesh> surface_, scene_;
  PinholeView eye_;               // with the scene's and surface's depth range (pass 1)
  PinholeView eye_surface_view_;  // the same eye, the surface's depth range (pass 2 visibility)
  RenderTarget desired_;          // eye size, SRGB8_ALPHA8 + depth (the scene's)
  RenderTarget eye_surface_;      // eye size, the surface's encoded depth (pass 2 visibility)
  RenderTarget atlas_;            // projectors side by side, RGBA8 packed frames
};

// A "desktop": the image on a virtual plane facing the eye, `distance` in front of it, sized to
// fill the eye's view exactly (so the desired image is the image itself, resampled).
Mesh desktopPlane(const cv::Mat& image, const PinholeView& eye, double distance);

}  // namespace procam::render
