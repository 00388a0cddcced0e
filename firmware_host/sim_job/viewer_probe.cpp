#include "firmware_host/sim_job/viewer_probe.hpp"

#include <algorithm>
#include <array>
#include <optional>

namespace procam::host {

ViewerProbe::ViewerProbe(hw::sim::OfficeWorld& world, unit::DisplayPipeline& display,
                         cv::Mat content, double desktop_distance_mm, int frames)
    : world_(world),
      eye_(world),
      display_(&display),
      content_(std::move(content)),
      distance_mm_(desktop_distance_mm),
      frames_(std::max(1, frames)) {}

std::expected<unit::DisplayDrives, std::string> ViewerProbe::draw(const cv::Mat& image,
                                                                  const unit::Gaze& gaze,
                                                                  std::int64_t frame) {
  if (auto r = display_->setDesktop(image, distance_mm_); !r) return std::unexpected(r.error());
  return display_->renderDrives(gaze, frame);
}

std::expected<cv::Mat, std::string> ViewerProbe::look(const std::vector<cv::Mat>& drive,
                                                      const unit::Gaze& gaze, std::int64_t frame) {
  auto words = display_->packWords(drive, frame);
  if (!words) return std::unexpected(words.error());
  return eye_.image(unit::simEye(display_->eyeView(gaze, frame)), *words, frame);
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

std::expected<ViewerFigures, std::string> ViewerProbe::measure(
    const unit::Gaze& gaze, std::int64_t frame, bool with_uncorrected,
    const std::optional<unit::DisplayFrameSource::Shown>& shown) {
  const bool with_shown = shown && shown->drive != nullptr && !display_->stereo();
  const cv::Size eye_size = display_->eyeView(gaze, frame).size();
  const cv::Mat white(eye_size, CV_8UC3, cv::Scalar::all(255));
  const std::vector<cv::Mat> black = uniformDrive(0);
  ViewerFigures out;
  out.eye_mm = gaze.head_mm;
  out.frame = frame;
  // The pictures per eye (stereo alternates them by frame; mono draws once).
  std::array<std::optional<unit::DisplayDrives>, 2> content, whites;
  cv::Mat desired, content_sum, white_sum, black_sum, unc_sum, unc_white_sum, shown_sum;
  cv::Mat on_first, off_first, white_first, black_first;
  std::vector<cv::Mat> unc_drive;
  const std::vector<cv::Mat> full = uniformDrive(255);
  for (int k = 0; k < frames_; ++k) {
    const std::int64_t f = frame + k;
    const auto e = static_cast<std::size_t>(display_->eyeOf(f));
    if (!content[e]) {
      auto c = draw(content_, gaze, f);
      if (!c) return std::unexpected(c.error());
      content[e] = std::move(*c);
      auto w = draw(white, gaze, f);
      if (!w) return std::unexpected(w.error());
      whites[e] = std::move(*w);
    }
    if (desired.empty()) desired = content[e]->desired;
    auto c = look(content[e]->drive, gaze, f);
    if (!c) return std::unexpected(c.error());
    auto w = look(whites[e]->drive, gaze, f);
    if (!w) return std::unexpected(w.error());
    auto b = look(black, gaze, f);
    if (!b) return std::unexpected(b.error());
    if (k == 0) {
      on_first = *c, white_first = *w, black_first = *b;
      // The same picture with the code words zeroed: only the pattern planes differ.
      display_->setScanning(false);
      auto off = look(content[e]->drive, gaze, f);
      display_->setScanning(true);
      if (!off) return std::unexpected(off.error());
      off_first = *off;
    }
    accumulate(content_sum, *c);
    accumulate(white_sum, *w);
    accumulate(black_sum, *b);
    if (with_shown) {
      auto seen = look(*shown->drive, gaze, f);
      if (!seen) return std::unexpected(seen.error());
      accumulate(shown_sum, *seen);
    }
    if (with_uncorrected) {
      if (unc_drive.empty())
        for (int j = 0; j < display_->projectorCount(); ++j)
          unc_drive.push_back(unit::srgbToDrive(desired, display_->projectorSize(j)));
      auto u = look(unc_drive, gaze, f);
      if (!u) return std::unexpected(u.error());
      auto uw = look(full, gaze, f);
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
  const cv::Mat want_linear = unit::desiredLinear(desired);
  const cv::Mat want = unit::greyLevels(want_linear);
  const cv::Mat seen = unit::greyLevels(unit::viewerLinear(content_sum, white_sum, black_sum));
  out.corrected = unit::psnr(seen, want, mask);
  out.global_fit = unit::fitGainOffset(content_sum, want_linear, mask);
  {
    std::vector<float> lit;
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x)
        if (mask.at<std::uint8_t>(y, x))
          lit.push_back(white_sum.at<float>(y, x) - black_sum.at<float>(y, x));
    if (lit.size() > 20) {
      std::sort(lit.begin(), lit.end());
      const auto at = [&](double q) {
        return lit[static_cast<std::size_t>(q * static_cast<double>(lit.size() - 1))];
      };
      if (at(0.5) > 0) out.white_spread = (at(0.95) - at(0.05)) / at(0.5);
    }
  }
  out.corrected_global =
      unit::psnr(unit::greyLevels(unit::applyGainOffset(content_sum, out.global_fit)), want, mask);
  if (with_shown) {
    out.shown = unit::psnr(unit::greyLevels(unit::viewerLinear(shown_sum, white_sum, black_sum)),
                           want, mask);
    out.shown_drawn_for = shown->frame;
  }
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
  std::array<std::optional<unit::DisplayDrives>, 2> whites;
  cv::Mat white;
  for (int k = 0; k < frames_; ++k) {
    const std::int64_t f = frame + k;
    const auto e = static_cast<std::size_t>(display_->eyeOf(f));
    if (!whites[e]) {
      auto w = draw(white_img, gaze, f);
      if (!w) return std::unexpected(w.error());
      whites[e] = std::move(*w);
    }
    auto w = look(whites[e]->drive, gaze, f);
    if (!w) return std::unexpected(w.error());
    accumulate(white, *w);
  }
  white /= frames_;
  auto black = look(uniformDrive(0), gaze, frame);
  if (!black) return std::unexpected(black.error());
  std::vector<cv::Mat> singles;
  for (int j = 0; j < display_->projectorCount(); ++j) {
    std::vector<cv::Mat> drive = uniformDrive(0);
    if (display_->rendererIndex(j) >= 0)
      drive[static_cast<std::size_t>(j)].setTo(cv::Scalar::all(255));
    auto s = look(drive, gaze, frame);
    if (!s) return std::unexpected(s.error());
    singles.push_back(std::move(*s));
  }
  auto unblended = look(uniformDrive(255), gaze, frame);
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
