#pragma once
// The unit's display side, frame by frame: the tracked viewer's eye(s), the GPU renderer (pass 1
// desired image from the eye, pass 2 per projector, blend, lens warp, packing into the plan's
// slots with the hidden pattern planes), per-projector test-pattern overrides, and the packed
// frames for scanout (or for the simulated projectors).
//
// Frame format: every packed frame is the renderer's CV_8UC4 (R, G, B, A bytes; slot k at
// render::planeLocation(k)). Give hw::sim::LightTransport / DisplayedFrames the PlaneWordFn
// unit::rendererPlaneWord (display_packing.hpp) to read them; rendererFrameWords() converts to
// the simulation's CV_32SC1 words where a consumer wants those.
//
// Code words: bit p of a pixel's word is pattern index p of the unit's code set
// (sim_unit_codes.hpp: Gray-coded column bits most significant first, then the row bits), the
// set the hidden-scan stream decodes. With scanning off
// the words are all zero: the pattern planes still go (the plan is unchanged), carrying nothing.
//
// Stereo (frame-sequential, for shutter glasses): with `stereo` on, even frames are drawn for
// the left eye and odd frames for the right, the eyes `ipd_mm` apart along the head's right
// direction (gaze direction x world up), both looking parallel to the head's gaze. Each eye then
// sees 30 images a second; the glasses' sync follows the frame parity. Off: one eye at the
// tracked position every frame.
//
// Uncalibrated projectors (DeviceCalibration::calibrated false) are left dark: their frames are
// all zero (no light, no pattern planes). Not thread-safe: call from the EGL context's thread.
#include <cstdint>
#include <expected>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/display/display_test_patterns.hpp"
#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "render/egl_context.hpp"
#include "render/renderer.hpp"
#include "sched/slot_plan.hpp"

namespace procam::unit {

struct DisplayOptions {
  cv::Size eye_size{1024, 768};
  double eye_fov_deg = 60;       // horizontal
  render::SceneShading shading;  // pass 1 lighting (off for images that carry their own)
  render::BlendOptions blend;
  bool blend_enabled = true;
  bool stereo = false;
  double ipd_mm = 63;  // interpupillary distance (adult median, Dodgson 2004)
  TestPatternOptions patterns;
};

// Where the viewer is and looks (world mm, z up): the tracker's head position (between the eyes).
struct Gaze {
  cv::Vec3d head_mm{0, 0, 0};
  cv::Vec3d target_mm{0, 0, 1};
};

struct DisplayFrame {
  std::int64_t frame = 0;
  int eye = 0;                  // 0: the one eye (mono) or the left, 1: the right
  render::PinholeView view;     // the eye this frame was drawn for
  std::vector<cv::Mat> packed;  // per projector (calibration order): CV_8UC4, renderer byte order
  cv::Mat desired;              // CV_8UC3 BGR sRGB: what the eye should see
};

// A frame's drive images before packing (renderDrives): what the GPU's composite wrote per
// projector, or its test pattern; the picture part of a frame, which packWords() turns into any
// frame's slot words (the code planes change every frame, the picture need not).
struct DisplayDrives {
  int eye = 0;
  render::PinholeView view;    // the eye they were drawn for
  std::vector<cv::Mat> drive;  // per projector: CV_8UC3 BGR drive levels; empty: left dark
  cv::Mat desired;             // CV_8UC3 BGR sRGB (empty when every projector shows a pattern)
};

class DisplayPipeline {
 public:
  // Projectors come from calib.projectors (their order is the plan's). The plan must have as
  // many projectors as the calibration and slots_per_frame <= 24.
  static std::expected<std::unique_ptr<DisplayPipeline>, std::string> create(
      const render::EglContext& context, const UnitCalibration& calib, const sched::SlotPlan& plan,
      const DisplayOptions& options = {});
  DisplayPipeline(const DisplayPipeline&) = delete;
  DisplayPipeline& operator=(const DisplayPipeline&) = delete;

  // The display surface in world coordinates (per surface-model update; recomputes blending).
  std::expected<void, std::string> setSurface(const render::Mesh& surface);
  // Content: a 3D scene in world coordinates, or a head-locked desktop image on a virtual plane
  // `distance_mm` in front of the eye filling its view (re-placed whenever the eye moves).
  std::expected<void, std::string> setScene(const render::Mesh& scene);
  std::expected<void, std::string> setDesktop(const cv::Mat& image_bgr, double distance_mm);
  // The console's override: projector shows `pattern` instead of rendered content (nullopt: back
  // to content). Fails on a projector index out of range.
  std::expected<void, std::string> setTestPattern(int projector,
                                                  std::optional<TestPattern> pattern);
  void setScanning(bool on) { scanning_ = on; }
  bool scanning() const { return scanning_; }

  // The eye drawn for `frame` (mono, or the stereo eye of the frame's parity).
  render::PinholeView eyeView(const Gaze& gaze, std::int64_t frame) const;
  int eyeOf(std::int64_t frame) const { return options_.stereo ? static_cast<int>(frame & 1) : 0; }
  bool stereo() const { return options_.stereo; }

  // Renders and packs frame `frame` of the plan for the viewer.
  std::expected<DisplayFrame, std::string> renderFrame(const Gaze& gaze, std::int64_t frame);

  // Passes 1 and 2 and the composite for the viewer, without the GPU's packing: the drive images
  // read back (test-pattern projectors get their pattern). packWords(drives, f) of them equals
  // renderFrame(gaze, f)'s packed frames as slot words, for every frame f drawn for the same eye.
  std::expected<DisplayDrives, std::string> renderDrives(const Gaze& gaze, std::int64_t frame);
  // CPU-packs drive images (CV_8UC3 BGR, linear drive levels, one per projector, each of its
  // size; an empty Mat leaves that projector dark) with the pattern planes straight into the
  // simulation's slot words (CV_32SC1, bit k = slot k; packDriveWords): what the SimUnit's frame
  // source hands over, also for test patterns and baselines that bypass the renderer.
  std::expected<std::vector<cv::Mat>, std::string> packWords(const std::vector<cv::Mat>& drive,
                                                             std::int64_t frame) const;
  // The same into `out` (one Mat a projector), reusing buffers of the right size and type.
  std::expected<void, std::string> packWordsInto(const std::vector<cv::Mat>& drive,
                                                 std::int64_t frame,
                                                 std::vector<cv::Mat>& out) const;

  int projectorCount() const { return static_cast<int>(projectors_.size()); }
  cv::Size projectorSize(int projector) const;
  // Code words given to projector's pattern planes (CV_32SC1, bit p = pattern p); zero when off.
  cv::Mat codeWords(int projector) const;
  // The renderer's index of a projector, -1 for one left dark (previews: blend masks, drives).
  int rendererIndex(int projector) const {
    return projectors_[static_cast<std::size_t>(projector)].renderer_index;
  }
  const render::Renderer& renderer() const { return *renderer_; }
  const sched::SlotPlan& plan() const { return plan_; }

 private:
  struct Projector {
    std::string name;
    cv::Size size;
    int renderer_index = -1;
    cv::Mat codes;  // CV_32SC1
    std::optional<TestPattern> pattern;
  };
  DisplayPipeline() = default;
  cv::Mat zeroCodes(int projector) const;
  // Content checks, the desktop placed for `view`, the renderer's code words up to date.
  std::expected<void, std::string> prepareContent(const render::PinholeView& view);
  std::vector<int> rendererProjectors() const;
  bool anyContent() const;

  DisplayOptions options_;
  sched::SlotPlan plan_;
  std::vector<Projector> projectors_;
  std::unique_ptr<render::Renderer> renderer_;
  bool scanning_ = true, has_surface_ = false, has_scene_ = false;
  bool renderer_codes_on_ = true;  // what the renderer's code textures hold
  cv::Mat desktop_;                // non-empty: the content is a head-locked desktop
  double desktop_distance_mm_ = 0;
  std::optional<glm::dmat4> desktop_for_;  // the eye pose the desktop plane was placed for
};

// Linear drive levels for an sRGB image (what the composite does for a linear-response projector),
// resized to `size` (bilinear; the image's own size when empty).
cv::Mat srgbToDrive(const cv::Mat& bgr_srgb, cv::Size size = {});

}  // namespace procam::unit
