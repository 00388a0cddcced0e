#include "firmware_host/display/display_pipeline.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "firmware_host/display/display_packing.hpp"
#include "firmware_host/unit/unit_codes.hpp"
#include "render/pinhole_view.hpp"
#include "vision/code_pattern.hpp"

namespace procam::unit {
namespace {

// Bit p of a pixel's word is lit where pattern index p of the unit's code set is lit: the same
// code set (sim_unit_codes.hpp) the hidden-scan stream decodes, so what the projectors hide is
// what the cameras' decoders expect (most significant column bit first).
std::expected<cv::Mat, std::string> codeWordsFor(cv::Size size, int patterns,
                                                 const std::string& name) {
  auto set = makeUnitCodeSet(patterns, /*references=*/false, size);
  if (!set) return std::unexpected("projector '" + name + "': codes: " + set.error());
  if (set->patterns.size() > 32)
    return std::unexpected("projector '" + name + "': plan code_patterns " +
                           std::to_string(patterns) + ", expected at most 32");
  cv::Mat words(size, CV_32SC1, cv::Scalar(0));
  for (std::size_t p = 0; p < set->patterns.size(); ++p) {
    const cv::Mat& plane = set->patterns[p];
    for (int y = 0; y < size.height; ++y) {
      const auto* in = plane.ptr<std::uint8_t>(y);
      auto* w = words.ptr<std::uint32_t>(y);
      for (int x = 0; x < size.width; ++x)
        if (in[x]) w[x] |= 1u << p;
    }
  }
  return words;
}

sched::FramePlan rendererPlan(const sched::FramePlan& full,
                              const std::vector<int>& renderer_to_projector) {
  sched::FramePlan p;
  for (int j : renderer_to_projector)
    p.projectors.push_back(full.projectors[static_cast<std::size_t>(j)]);
  return p;
}

double srgbDecode(double e) {
  return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4);
}

}  // namespace

cv::Mat srgbToDrive(const cv::Mat& bgr_srgb, cv::Size size) {
  cv::Mat lut(1, 256, CV_8U);
  for (int i = 0; i < 256; ++i)
    lut.at<std::uint8_t>(i) = static_cast<std::uint8_t>(std::lround(255.0 * srgbDecode(i / 255.0)));
  cv::Mat linear;
  cv::LUT(bgr_srgb, lut, linear);
  if (size.empty() || size == linear.size()) return linear;
  // Resample in linear light (drive levels are light), as a projector's scaler would not, but
  // the baseline should differ from the corrected display only in geometry.
  cv::Mat out;
  cv::resize(linear, out, size, 0, 0, cv::INTER_LINEAR);
  return out;
}

std::expected<std::unique_ptr<DisplayPipeline>, std::string> DisplayPipeline::create(
    const render::EglContext& context, const UnitCalibration& calib, const sched::SlotPlan& plan,
    const DisplayOptions& options) {
  if (plan.frames.empty()) return std::unexpected("display: slot plan has no frames");
  if (plan.projectors != static_cast<int>(calib.projectors.size()))
    return std::unexpected("display: slot plan has " + std::to_string(plan.projectors) +
                           " projectors, the calibration " +
                           std::to_string(calib.projectors.size()) + ", expected the same");
  if (plan.slots_per_frame > 24)
    return std::unexpected("display: slot plan has " + std::to_string(plan.slots_per_frame) +
                           " slots a frame, expected at most 24 (one 24-bit video frame)");
  if (options.eye_size.width <= 0 || options.eye_size.height <= 0 ||
      !(options.eye_fov_deg > 0 && options.eye_fov_deg < 170))
    return std::unexpected("display: eye size " + std::to_string(options.eye_size.width) + "x" +
                           std::to_string(options.eye_size.height) + ", field of view " +
                           std::to_string(options.eye_fov_deg) +
                           " deg, expected a positive size and 0 < fov < 170");
  std::unique_ptr<DisplayPipeline> d(new DisplayPipeline);
  d->options_ = options;
  d->plan_ = plan;
  std::vector<render::ProjectorSetup> setups;
  for (const auto& p : calib.projectors) {
    Projector pr;
    pr.name = p.name;
    pr.size = p.model.size;
    if (pr.size.width <= 0 || pr.size.height <= 0)
      return std::unexpected("display: projector '" + p.name + "': image size unknown");
    auto words = codeWordsFor(pr.size, plan.code_patterns, p.name);
    if (!words) return std::unexpected("display: " + words.error());
    pr.codes = std::move(*words);
    if (p.calibrated) {
      pr.renderer_index = static_cast<int>(setups.size());
      setups.push_back({p.name, p.model, p.world_to_device, render::ProjectorResponse::linear()});
    }
    d->projectors_.push_back(std::move(pr));
  }
  if (setups.empty())
    return std::unexpected("display: no calibrated projector, expected at least one");
  render::RendererOptions ro;
  ro.eye_size = options.eye_size;
  ro.shading = options.shading;
  ro.blend = options.blend;
  ro.blend_enabled = options.blend_enabled;
  auto r = render::Renderer::create(context, std::move(setups), ro);
  if (!r) return std::unexpected("display: " + r.error());
  d->renderer_ = std::move(*r);
  for (const auto& p : d->projectors_)
    if (p.renderer_index >= 0)
      if (auto ok = d->renderer_->setCodes(p.renderer_index, p.codes); !ok)
        return std::unexpected("display: " + ok.error());
  return d;
}

std::expected<void, std::string> DisplayPipeline::setSurface(const render::Mesh& surface) {
  auto ok = renderer_->setSurface(surface);
  if (!ok) return std::unexpected("display: surface: " + ok.error());
  has_surface_ = true;
  return {};
}

std::expected<void, std::string> DisplayPipeline::setScene(const render::Mesh& scene) {
  auto ok = renderer_->setScene(scene);
  if (!ok) return std::unexpected("display: scene: " + ok.error());
  desktop_.release();
  desktop_for_.reset();
  has_scene_ = true;
  return {};
}

std::expected<void, std::string> DisplayPipeline::setDesktop(const cv::Mat& image_bgr,
                                                             double distance_mm) {
  if (image_bgr.empty() || (image_bgr.type() != CV_8UC3 && image_bgr.type() != CV_8UC4))
    return std::unexpected("display: desktop image: expected a non-empty 8-bit BGR or BGRA image");
  if (!(distance_mm > 0))
    return std::unexpected("display: desktop distance " + std::to_string(distance_mm) +
                           " mm, expected > 0");
  desktop_ = image_bgr.clone();
  desktop_distance_mm_ = distance_mm;
  desktop_for_.reset();
  has_scene_ = true;
  return {};
}

std::expected<void, std::string> DisplayPipeline::setTestPattern(
    int projector, std::optional<TestPattern> pattern) {
  if (projector < 0 || projector >= projectorCount())
    return std::unexpected("display: test pattern: projector " + std::to_string(projector) +
                           ", expected 0.." + std::to_string(projectorCount() - 1));
  projectors_[static_cast<std::size_t>(projector)].pattern = pattern;
  return {};
}

cv::Size DisplayPipeline::projectorSize(int projector) const {
  return projectors_[static_cast<std::size_t>(projector)].size;
}

cv::Mat DisplayPipeline::zeroCodes(int projector) const {
  return cv::Mat(projectorSize(projector), CV_32SC1, cv::Scalar(0));
}

cv::Mat DisplayPipeline::codeWords(int projector) const {
  return scanning_ ? projectors_[static_cast<std::size_t>(projector)].codes : zeroCodes(projector);
}

render::PinholeView DisplayPipeline::eyeView(const Gaze& gaze, std::int64_t frame) const {
  cv::Vec3d eye = gaze.head_mm, target = gaze.target_mm;
  if (options_.stereo) {
    cv::Vec3d forward = target - eye;
    cv::Vec3d right = forward.cross(cv::Vec3d(0, 0, 1));
    if (cv::norm(right) < 1e-9) right = {1, 0, 0};  // looking straight up or down
    right /= cv::norm(right);
    const double side = eyeOf(frame) == 0 ? -0.5 : 0.5;
    eye += side * options_.ipd_mm * right;
    target += side * options_.ipd_mm * right;  // parallel gaze
  }
  return render::lookAtView({eye[0], eye[1], eye[2]}, {target[0], target[1], target[2]}, {0, 0, -1},
                            options_.eye_size, options_.eye_fov_deg);
}

std::vector<int> DisplayPipeline::rendererProjectors() const {
  std::vector<int> out;
  for (int j = 0; j < projectorCount(); ++j)
    if (projectors_[static_cast<std::size_t>(j)].renderer_index >= 0) out.push_back(j);
  return out;
}

bool DisplayPipeline::anyContent() const {
  for (const auto& p : projectors_)
    if (p.renderer_index >= 0 && !p.pattern) return true;
  return false;
}

std::expected<void, std::string> DisplayPipeline::prepareContent(const render::PinholeView& view) {
  if (!has_surface_) return std::unexpected("display: no surface yet (setSurface first)");
  if (!has_scene_) return std::unexpected("display: no content yet (setScene or setDesktop first)");
  if (!desktop_.empty() && (!desktop_for_ || *desktop_for_ != view.world_to_device)) {
    auto ok = renderer_->setScene(render::desktopPlane(desktop_, view, desktop_distance_mm_));
    if (!ok) return std::unexpected("display: desktop: " + ok.error());
    desktop_for_ = view.world_to_device;
  }
  // Scanning switched: upload the words (zero when off) once; the stored codes stay.
  if (renderer_codes_on_ != scanning_) {
    for (int j : rendererProjectors()) {
      auto ok = renderer_->setCodes(rendererIndex(j), codeWords(j));
      if (!ok) return std::unexpected("display: " + ok.error());
    }
    renderer_codes_on_ = scanning_;
  }
  return {};
}

std::expected<DisplayDrives, std::string> DisplayPipeline::renderDrives(const Gaze& gaze,
                                                                        std::int64_t frame) {
  if (frame < 0)
    return std::unexpected("display: frame " + std::to_string(frame) + ", expected >= 0");
  DisplayDrives out;
  out.eye = eyeOf(frame);
  out.view = eyeView(gaze, frame);
  if (anyContent()) {
    if (auto ok = prepareContent(out.view); !ok) return std::unexpected(ok.error());
    if (auto ok = renderer_->renderDesired(out.view); !ok)
      return std::unexpected("display: frame " + std::to_string(frame) + ": " + ok.error());
    if (auto ok = renderer_->renderProjectors(); !ok)
      return std::unexpected("display: frame " + std::to_string(frame) + ": " + ok.error());
    out.desired = renderer_->desiredImage();
  }
  for (int j = 0; j < projectorCount(); ++j) {
    const Projector& p = projectors_[static_cast<std::size_t>(j)];
    if (p.renderer_index < 0)
      out.drive.emplace_back();
    else if (p.pattern)
      out.drive.push_back(makeTestPattern(*p.pattern, p.size, j, options_.patterns));
    else
      out.drive.push_back(renderer_->driveImage(p.renderer_index));
  }
  return out;
}

std::expected<std::vector<cv::Mat>, std::string> DisplayPipeline::packWords(
    const std::vector<cv::Mat>& drive, std::int64_t frame) const {
  std::vector<cv::Mat> out;
  if (auto r = packWordsInto(drive, frame, out); !r) return std::unexpected(r.error());
  return out;
}

std::expected<void, std::string> DisplayPipeline::packWordsInto(const std::vector<cv::Mat>& drive,
                                                                std::int64_t frame,
                                                                std::vector<cv::Mat>& out) const {
  if (drive.size() != projectors_.size())
    return std::unexpected("display: pack: " + std::to_string(drive.size()) +
                           " drive images, expected one per projector (" +
                           std::to_string(projectors_.size()) + ")");
  const sched::FramePlan& fp = plan_.frame(frame);
  out.resize(projectors_.size());
  for (int j = 0; j < projectorCount(); ++j) {
    const Projector& p = projectors_[static_cast<std::size_t>(j)];
    const cv::Mat& d = drive[static_cast<std::size_t>(j)];
    cv::Mat& words = out[static_cast<std::size_t>(j)];
    if (d.empty() || p.renderer_index < 0) {
      words.create(p.size, CV_32SC1);
      words.setTo(cv::Scalar(0));  // dark: no plane lit
      continue;
    }
    if (d.size() != p.size)
      return std::unexpected("display: pack: projector '" + p.name + "': drive image " +
                             std::to_string(d.cols) + "x" + std::to_string(d.rows) + ", expected " +
                             std::to_string(p.size.width) + "x" + std::to_string(p.size.height));
    if (auto r = packDriveWordsInto(d, fp.projectors[static_cast<std::size_t>(j)], frame,
                                    codeWords(j), words);
        !r)
      return std::unexpected("display: projector '" + p.name + "': " + r.error());
  }
  return {};
}

std::expected<DisplayFrame, std::string> DisplayPipeline::renderFrame(const Gaze& gaze,
                                                                      std::int64_t frame) {
  if (frame < 0)
    return std::unexpected("display: frame " + std::to_string(frame) + ", expected >= 0");
  DisplayFrame out;
  out.frame = frame;
  out.eye = eyeOf(frame);
  out.view = eyeView(gaze, frame);
  const sched::FramePlan& fp = plan_.frame(frame);

  const std::vector<int> renderer_to_projector = rendererProjectors();
  if (anyContent()) {
    if (auto ok = prepareContent(out.view); !ok) return std::unexpected(ok.error());
    auto ok = renderer_->renderFrame(out.view, rendererPlan(fp, renderer_to_projector), frame);
    if (!ok) return std::unexpected("display: frame " + std::to_string(frame) + ": " + ok.error());
    out.desired = renderer_->desiredImage();
  }
  for (int j = 0; j < projectorCount(); ++j) {
    const Projector& p = projectors_[static_cast<std::size_t>(j)];
    if (p.renderer_index < 0) {
      out.packed.emplace_back(p.size, CV_8UC4, cv::Scalar(0, 0, 0, 255));
    } else if (p.pattern) {
      auto packed = packDriveImage(makeTestPattern(*p.pattern, p.size, j, options_.patterns),
                                   fp.projectors[static_cast<std::size_t>(j)], frame, codeWords(j));
      if (!packed) return std::unexpected("display: projector '" + p.name + "': " + packed.error());
      out.packed.push_back(std::move(*packed));
    } else {
      out.packed.push_back(renderer_->packedFrame(p.renderer_index));
    }
  }
  return out;
}

}  // namespace procam::unit
