#pragma once
// What the tracked viewer sees in the simulated office, measured while the unit runs: the eye
// image of the frames the unit is about to show, against the desired image, normalised by the
// eye images of a white and a black desired image through the same projectors and plan
// (firmware_host/ground_truth/viewer_metrics.hpp says why that cancels albedo, fall-off and
// blending). Beside it the uncorrected figure: every projector showing the desired image directly,
// as a plain projector would. The probe's frames go to its own eye-image cache on the unit's world
// (unit/display_eye_cache.hpp), never to the light transport the unit's cameras capture through.
//
// Cost: the pictures are drawn once per eye (DisplayPipeline::renderDrives: content and white;
// black is the all-zero drive, which lights no display plane whatever the blend) and packed on
// the CPU for each frame averaged; the eye's rays are cast once per probe, not once per image.
#include <expected>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "firmware_host/display/display_frame_source.hpp"
#include "firmware_host/display/display_pipeline.hpp"
#include "firmware_host/ground_truth/display_eye_cache.hpp"
#include "firmware_host/ground_truth/viewer_metrics.hpp"
#include "hw/sim/light_transport.hpp"

namespace procam::host {

struct ViewerFigures {
  cv::Vec3d eye_mm;
  std::int64_t frame = 0;
  unit::PsnrFigures corrected, uncorrected;
  // The corrected picture's raw eye image with one gain and offset for the whole image
  // (fitGainOffset), not normalised per pixel: blend and brightness errors count.
  unit::PsnrFigures corrected_global;
  unit::GainOffset global_fit;
  // Brightness on its own: the eye's full-white image less its black one over the covered
  // pixels, (p95 - p05) / median (0: perfectly even). What the normalised figure divides out.
  double white_spread = 0;
  // The picture the display last packed (measure()'s `shown`), drawn for an earlier gaze while
  // a redraw is on its way, seen from this one: the error a pending redraw leaves.
  std::optional<unit::PsnrFigures> shown;
  std::int64_t shown_drawn_for = -1;  // the frame whose gaze that picture was drawn for
  unit::GreyDifference scanning;      // scanning on against off, one frame
  cv::Mat corrected_side_by_side, uncorrected_side_by_side;  // CV_8UC3, for the report
};

struct BlendFigures {
  unit::BlendUniformity blended, unblended;
  cv::Mat overlap;  // colour map of projectors per pixel
};

class ViewerProbe {
 public:
  // `frames`: frames averaged per figure (the display's temporal dithering spans frames).
  ViewerProbe(hw::sim::OfficeWorld& world, unit::DisplayPipeline& display, cv::Mat content,
              double desktop_distance_mm, int frames = 4);

  // `shown`, when given (mono displays): also the figure of that drawing's drive images.
  std::expected<ViewerFigures, std::string> measure(
      const unit::Gaze& gaze, std::int64_t frame, bool with_uncorrected,
      const std::optional<unit::DisplayFrameSource::Shown>& shown = std::nullopt);
  std::expected<BlendFigures, std::string> blend(const unit::Gaze& gaze, std::int64_t frame);
  // After a recalibration the unit builds a new display pipeline.
  void setDisplay(unit::DisplayPipeline& display) { display_ = &display; }

 private:
  // The drive images of `image` on the desktop for the eye of `frame`.
  std::expected<unit::DisplayDrives, std::string> draw(const cv::Mat& image, const unit::Gaze& gaze,
                                                       std::int64_t frame);
  // The eye image of frame `frame` showing `drive` (packed with that frame's code planes).
  std::expected<cv::Mat, std::string> look(const std::vector<cv::Mat>& drive,
                                           const unit::Gaze& gaze, std::int64_t frame);
  std::vector<cv::Mat> uniformDrive(int level) const;

  hw::sim::OfficeWorld& world_;
  unit::EyeImageCache eye_;
  unit::DisplayPipeline* display_;
  cv::Mat content_;
  double distance_mm_;
  int frames_;
};

}  // namespace procam::host
