#pragma once
// The code set a unit's plan projects: which structured-light plane each (role, pattern index) of
// a slot stands for, shared by the frame composer (that draws the planes) and the hidden-scan
// stream (that decodes them). Pattern index p of a plan with n code patterns is column bit
// n-1-p of a Gray code (most significant first, as vision's "cols" layout orders them); a plan
// with as many patterns as the column and row bits together continues with the row bits.
#include <expected>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "sched/slot_plan.hpp"
#include "vision/code_pattern.hpp"
#include "vision/sequence_layout.hpp"

namespace procam::unit {

struct UnitCodeSet {
  vision::CodeSpec spec;
  // The decoder's frames: white, black (when the plan has references), then pattern 0, 1, ...
  std::vector<vision::FrameTag> frames;
  std::vector<cv::Mat> patterns;  // CV_8UC1 (255 lit) of pattern index p, projector size

  // The decoder frame a captured slot is, or nullopt for roles and indices outside the set.
  std::optional<vision::FrameTag> tagOf(sched::SlotRole role, int pattern) const;
  // The 8-bit plane a slot of this role shows (pattern, complement, white, black), or an empty Mat.
  cv::Mat planeOf(sched::SlotRole role, int pattern) const;
  cv::Mat white, black;
};

// Fails, naming the plan's code_patterns and the bits the projector size needs, when the count
// fits neither the columns alone nor columns and rows.
std::expected<UnitCodeSet, std::string> makeUnitCodeSet(int code_patterns, bool references,
                                                        cv::Size projector);

}  // namespace procam::unit
