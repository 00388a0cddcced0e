#pragma once
// Packed projector frames made on the CPU from a plan's slots: the frame source of scans before
// a surface model exists, and of tests. (The GPU renderer makes these in the run mode.)
//
// Display slots: DLP pattern-mode planes all last one slot, so the light of a pixel over the
// frame is the number of its lit display planes; a drive level v (0..255) of an LED group with n
// display planes lights the planes whose display index is below q = round(v * n / 255)
// (thermometer code, no dither: a level is exact to 1/n). Pattern, complement, white and black
// slots show the planes of the unit's code set (sim_unit_codes.hpp, vision::renderSequence's
// planes); dark slots are off. Bit k of the CV_32SC1 result is slot k (hw/sim/projector_frames).
//
// Frames are cached per (projector, slot list): a plan cycle repeats few distinct slot lists per
// projector, so after the first cycle composing costs a lookup. The returned Mat is shared with
// the cache: read it, don't write it.
#include <cstdint>
#include <expected>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/unit/unit_codes.hpp"
#include "sched/slot_plan.hpp"

namespace procam::unit {

class CpuFrameComposer {
 public:
  // One code set per projector size; `sizes` in the unit's projector order.
  static std::expected<CpuFrameComposer, std::string> create(const std::vector<cv::Size>& sizes,
                                                             int code_patterns, bool references);

  // What the display slots show: a uniform level in [0, 1] (default 0.5) or an 8-bit image of
  // the projector's size (CV_8UC1).
  std::expected<void, std::string> setGrey(int projector, double level);
  std::expected<void, std::string> setImage(int projector, const cv::Mat& image);

  // The packed frame of `slots` (one frame of the plan) for projector `projector`.
  std::expected<cv::Mat, std::string> compose(int projector, const std::vector<sched::Slot>& slots);

  const UnitCodeSet& codes(int projector) const {
    return codes_[static_cast<std::size_t>(projector)];
  }
  int projectorCount() const { return static_cast<int>(sizes_.size()); }

 private:
  struct Cached {
    std::vector<sched::Slot> slots;
    cv::Mat packed;
  };
  static constexpr std::size_t kCachePerProjector = 32;

  std::vector<cv::Size> sizes_;
  std::vector<UnitCodeSet> codes_;
  std::vector<cv::Mat> drive_;  // CV_8UC1 drive level per projector
  std::vector<std::vector<Cached>> cache_;
};

}  // namespace procam::unit
