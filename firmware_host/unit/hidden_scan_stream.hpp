#pragma once
// Keeps scanning while the unit displays: every valid capture of a pattern or reference slot goes
// to the streaming decoder of its (camera, projector) pair; when that pair's code set is complete
// the decoded maps are handed on and the decoder starts the next set. Invalid captures are
// rejected and counted, never decoded. A set spans less than one plan cycle: a frame the set
// already has (the last pass lost one of its captures) or a capture a whole cycle after the
// set's first frame starts the set over, so a set holds each code frame once, all from the
// cycle's length of frames before it completed (its end may be the previous pass's tail).
//
// Motion (motion_mask.hpp). The plan shows a set's white and black first, so they cannot
// bracket its codes; a set's references are compared instead with those of the same pair's
// previous set (one cycle before: 110 frames in the 1998 unit's plan), and each code capture
// with the set's own references; the camera's noise is measured per set from its first code
// plane against its references (lit pixels against white, dark ones against black). Pixels
// that changed are dropped from the set's maps before it is handed on (NaN: the model drops its
// point there until a set sees the pixel still). A set with more than reject_fraction of its
// decoded pixels dropped is not handed on (the light changed during it, not a person). A pair's
// first set has no neighbour: it is checked against its own references only. Plans without
// references are handed on unchecked.
// A pixel whose references differ from the previous set's changed before this set began (a
// board moved: change detection's input, to be modelled now) or during it (motion). They are
// told apart inside the set: such a pixel is kept when every coarse code capture (stripes
// MotionOptions::coarse_stripe_camera_pixels wide in the camera, where a pixel is rarely on an
// edge) is within the threshold of this set's white or its black, and passes the test against
// the references as every pixel does; otherwise it is dropped. The first version dropped every
// such pixel, and a moved board was modelled one cycle late (152 frames instead of 60).
#include <cstdint>
#include <expected>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/unit/motion_mask.hpp"
#include "firmware_host/unit/sim_unit.hpp"
#include "firmware_host/unit/sim_unit_codes.hpp"
#include "vision/decoder.hpp"

namespace procam::unit {

struct DecodedSet {
  int camera = 0, projector = 0;
  std::int64_t first_frame = 0, last_frame = 0;  // unit frames of the set's captures
  const vision::DecodeResult* maps = nullptr;    // valid during the callback
};

struct HiddenScanCounters {
  std::uint64_t accepted = 0;   // captures given to a decoder
  std::uint64_t rejected = 0;   // invalid captures (never decoded)
  std::uint64_t ignored = 0;    // valid, but no code plane (display, dark) or no such pair
  std::uint64_t restarted = 0;  // sets started over (a lost capture, or too old)
  std::uint64_t completed = 0;  // sets decoded and handed on
  std::uint64_t errors = 0;     // decoder refusals (wrong size or type)
  // Motion (completed sets only).
  std::uint64_t motion_checked = 0;     // sets checked for motion and handed on
  std::uint64_t motion_masked = 0;      // decoded pixels those sets lost to motion
  std::uint64_t motion_rejected = 0;    // sets not handed on: too much of them changed
  std::uint64_t without_neighbour = 0;  // of the checked, a pair's first: own references only
  // Decoded pixels of the handed-on sets whose references changed since the previous set and
  // whose codes agree with their own references (accepted changes: change detection's input).
  std::uint64_t motion_changes_accepted = 0;
};

class HiddenScanStream {
 public:
  using OnSet = std::function<void(const DecodedSet&)>;
  // camera_sizes / projector_sizes in the unit's order; `cycle_frames` the plan's cycle length.
  static std::expected<HiddenScanStream, std::string> create(
      const std::vector<cv::Size>& camera_sizes, const std::vector<cv::Size>& projector_sizes,
      int code_patterns, bool references, std::int64_t cycle_frames, int depth,
      const vision::DecodeOptions& options, OnSet on_set, const MotionOptions& motion = {});
  // For a unit's plan and cameras (SimUnit or HardwareUnit; 8- or 16-bit as they read out).
  static std::expected<HiddenScanStream, std::string> forUnit(const PlanRunner& unit,
                                                              const vision::DecodeOptions& options,
                                                              OnSet on_set,
                                                              const MotionOptions& motion = {});

  void consume(const MatchedCapture& capture);
  const HiddenScanCounters& counters() const { return counters_; }
  // The last decoder error (empty when none).
  const std::string& lastError() const { return last_error_; }

 private:
  // The motion check's state of one pair.
  struct Motion {
    cv::Mat prev_white, prev_black;  // the pair's last completed set's references
    cv::Mat white, black, first;     // this set's references and first code plane, as they come
    NoiseModel noise;                // measured from them
    bool ready = false;              // all three are in: the checks run
    cv::Mat mask;                    // this set's pixels that changed
    cv::Mat changed;                 // references differ from the previous set's (CV_8U)
    struct Waiting {
      std::size_t index;
      cv::Mat image;
    };
    std::vector<Waiting> waiting;  // code captures that came before them
  };
  struct Pair {
    vision::StreamingDecoder decoder;
    std::vector<bool> have;
    std::int64_t first = -1, last = -1;
    Motion motion;
    std::vector<bool> coarse;  // per decoder frame: a code plane with stripes wide in the camera
  };
  HiddenScanStream() = default;
  void restart(Pair& p);
  void clearSet(Pair& p);  // the set's frames and motion state (not the decoder's)
  void checkMotion(Pair& p, std::size_t index, const cv::Mat& image);
  // The tests of one code capture, once the set's references and noise are in.
  void checkCode(Pair& p, std::size_t index, const cv::Mat& image);
  // Applies the set's mask to result_; false when the set is not to be handed on.
  bool finishMotion(Pair& p);

  int projectors_ = 0;
  std::int64_t cycle_ = 1;
  bool references_ = false;  // frames 0 and 1 of every set are white and black
  MotionOptions motion_;
  std::vector<UnitCodeSet> codes_;  // per projector
  std::vector<Pair> pairs_;         // [camera * projectors + projector]
  vision::DecodeResult result_;
  OnSet on_set_;
  HiddenScanCounters counters_;
  std::string last_error_;
};

}  // namespace procam::unit
