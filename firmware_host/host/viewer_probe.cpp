#include "firmware_host/host/viewer_probe.hpp"

#include "firmware_host/unit/display_packing.hpp"

namespace procam::host {

ViewerProbe::ViewerProbe(hw::sim::OfficeWorld& world, unit::DisplayPipeline& display,
                         cv::Mat content, double desktop_distance_mm, int frames)
    : world_(world),
      light_(std::make_unique<hw::sim::LightTransport>(world, unit::rendererPlaneWord)),
      display_(&display),
      content_(std::move(content)),
      distance_mm_(desktop_distance_mm),
      frames_(std::max(1, frames)) {}

std::expected<cv::Mat, std::string> ViewerProbe::corrected(const cv::Mat& image,
                                                           const unit::Gaze& gaze,
                                                           std::int64_t frame, cv::Mat* desired) {
  if (auto r = display_->setDesktop(image, distance_mm_); !r) return std::unexpected(r.error());
  auto f = display_->renderFrame(gaze, frame);
  if (!f) return std::unexpected(f.error());
  if (desired) *desired = f->desired;
  return unit::viewFrame(*light_, f->packed, unit::simEye(f->view), frame);
}

std::expected<cv::Mat, std::string> ViewerProbe::direct(const std::vector<cv::Mat>& drive,
                                                        const unit::Gaze& gaze,
                                                        std::int64_t frame) {
  auto packed = display_->packDrive(drive, frame);
  if (!packed) return std::unexpected(packed.error());
  return unit::viewFrame(*light_, *packed, unit::simEye(display_->eyeView(gaze, frame)), frame);
}

std::vector<cv::Mat> ViewerProbe::uniformDrive(int level) const {
  std::vector<cv::Mat> d;
  for (int j = 0; j < display_->projectorCount(); ++j)
    d.emplace_back(display_->projectorSize(j), CV_8UC3, cv::Scalar::all(level));
  return d;
}

namespace {
// Running sums of eye images (each CV_32F).
void accumulate(cv::Mat& sum, const cv::Mat& img) {
  if (sum.empty())
    sum = img.clone();
  else
    sum += img;
}
}  // namespace

std::expected<ViewerFigures, std::string> ViewerProbe::measure(const unit::Gaze& gaze,
                                                               std::int64_t frame,
                                                               bool with_uncorrected) {
  const cv::Size eye_size = display_->eyeView(gaze, frame).size();
  const cv::Mat white(eye_size, CV_8UC3, cv::Scalar::all(255));
  const cv::Mat black(eye_size, CV_8UC3, cv::Scalar::all(0));
  ViewerFigures out;
  out.eye_mm = gaze.head_mm;
  out.frame = frame;
  cv::Mat desired, content_sum, white_sum, black_sum, unc_sum, unc_white_sum;
  cv::Mat on_first, off_first, white_first, black_first;
  std::vector<cv::Mat> unc_drive;
  for (int k = 0; k < frames_; ++k) {
    const std::int64_t f = frame + k;
    auto c = corrected(content_, gaze, f, &desired);
    if (!c) return std::unexpected(c.error());
    auto w = corrected(white, gaze, f, nullptr);
    if (!w) return std::unexpected(w.error());
    auto b = corrected(black, gaze, f, nullptr);
    if (!b) return std::unexpected(b.error());
    if (k == 0) {
      on_first = *c, white_first = *w, black_first = *b;
      display_->setScanning(false);
      auto off = corrected(content_, gaze, f, nullptr);
      display_->setScanning(true);
      if (!off) return std::unexpected(off.error());
      off_first = *off;
    }
    accumulate(content_sum, *c);
    accumulate(white_sum, *w);
    accumulate(black_sum, *b);
    if (with_uncorrected) {
      if (unc_drive.empty())
        for (int j = 0; j < display_->projectorCount(); ++j)
          unc_drive.push_back(unit::srgbToDrive(desired, display_->projectorSize(j)));
      auto u = direct(unc_drive, gaze, f);
      if (!u) return std::unexpected(u.error());
      auto uw = direct(uniformDrive(255), gaze, f);
      if (!uw) return std::unexpected(uw.error());
      accumulate(unc_sum, *u);
      accumulate(unc_white_sum, *uw);
    }
  }
  // Back to the content for the unit's own frames.
  if (auto r = display_->setDesktop(content_, distance_mm_); !r) return std::unexpected(r.error());
  const auto eye = unit::simEye(display_->eyeView(gaze, frame));
  const cv::Mat surface = unit::displaySurfacePixels(world_, eye);
  const cv::Mat mask = unit::coveredPixels(white_sum, black_sum, {}, surface);
  const cv::Mat want = unit::greyLevels(unit::desiredLinear(desired));
  const cv::Mat seen = unit::greyLevels(unit::viewerLinear(content_sum, white_sum, black_sum));
  out.corrected = unit::psnr(seen, want, mask);
  out.corrected_side_by_side = unit::sideBySide(seen, want, mask);
  if (with_uncorrected) {
    const cv::Mat seen_unc =
        unit::greyLevels(unit::viewerLinear(unc_sum, unc_white_sum, black_sum));
    out.uncorrected = unit::psnr(seen_unc, want, mask);
    out.uncorrected_side_by_side = unit::sideBySide(seen_unc, want, mask);
  }
  const cv::Mat on = unit::greyLevels(unit::viewerLinear(on_first, white_first, black_first));
  const cv::Mat off = unit::greyLevels(unit::viewerLinear(off_first, white_first, black_first));
  out.scanning = unit::greyDifference(on, off, mask);
  return out;
}

std::expected<BlendFigures, std::string> ViewerProbe::blend(const unit::Gaze& gaze,
                                                            std::int64_t frame) {
  const cv::Size eye_size = display_->eyeView(gaze, frame).size();
  const cv::Mat white_img(eye_size, CV_8UC3, cv::Scalar::all(255));
  const cv::Mat black_img(eye_size, CV_8UC3, cv::Scalar::all(0));
  cv::Mat white;
  for (int k = 0; k < frames_; ++k) {
    auto w = corrected(white_img, gaze, frame + k, nullptr);
    if (!w) return std::unexpected(w.error());
    accumulate(white, *w);
  }
  white /= frames_;
  auto black = corrected(black_img, gaze, frame, nullptr);
  if (!black) return std::unexpected(black.error());
  std::vector<cv::Mat> singles;
  for (int j = 0; j < display_->projectorCount(); ++j) {
    std::vector<cv::Mat> drive = uniformDrive(0);
    if (display_->rendererIndex(j) >= 0)
      drive[static_cast<std::size_t>(j)].setTo(cv::Scalar::all(255));
    auto s = direct(drive, gaze, frame);
    if (!s) return std::unexpected(s.error());
    singles.push_back(std::move(*s));
  }
  auto unblended = direct(uniformDrive(255), gaze, frame);
  if (!unblended) return std::unexpected(unblended.error());
  if (auto r = display_->setDesktop(content_, distance_mm_); !r) return std::unexpected(r.error());
  const cv::Mat surface =
      unit::displaySurfacePixels(world_, unit::simEye(display_->eyeView(gaze, frame)));
  const cv::Mat mask = unit::coveredPixels(white, *black, {}, surface);
  BlendFigures out;
  out.blended = unit::blendUniformity(white, *black, singles, mask);
  out.unblended = unit::blendUniformity(*unblended, *black, singles, mask);
  out.overlap = unit::overlapMap(*black, singles);
  return out;
}

}  // namespace procam::host
