#pragma once
// Keeps scanning while the unit displays: every valid capture of a pattern or reference slot goes
// to the streaming decoder of its (camera, projector) pair; when that pair's code set is complete
// the decoded maps are handed on and the decoder starts the next set. Invalid captures are
// rejected and counted, never decoded. A set is one pass of the plan: it starts only at the
// set's first frame (the white reference; captures before it are counted as unaligned), and a
// frame the set already has (the pass lost one of its captures) or a capture a whole cycle after
// the set's first frame starts it over, so a set holds each code frame once, all from one pass.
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
// Time (issue 16). A capture's own work (its decoding into the set, its tests against the set's
// references) is done when it is accepted; a set's heavier steps (the camera's noise from its
// first code plane, the set's finish, the changed pixels' tests and the hand-on) are queued and
// run a step at a time in what is left of the decode task's budget (runQueued), so one set's
// completion (1-4 ms) is spread over the frames before the pair's next set instead of landing
// on one decode run. A pair's queued steps are run at once, in order, before the pair takes a
// capture of its next set; consume() runs every step at once, as before.
// A pixel whose references differ from the previous set's changed before this set began (a
// board moved: change detection's input, to be modelled now) or during it (motion). They are
// told apart inside the set, once it is decoded: such a pixel is kept when every code capture
// on whose plane its own decoded coordinate lies MotionOptions::edge_margin_camera_pixels or
// more from a stripe edge (in camera pixels, through the local gradient of its codes) is within
// the threshold of this set's white or its black, and it passes the test against the references
// as every pixel does; otherwise it is dropped. The first version dropped every such pixel; the
// second tested the planes whose stripes were wide for the projector's whole image in the
// camera, which on the board (2-4 projector pixels a camera pixel, the camera's blur) dropped 569
// of wall_north's 1,570 changed board pixels in procamd's job as straddling edges.
#include <array>
#include <cstdint>
#include <deque>
#include <expected>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/unit/plan_runner.hpp"
#include "firmware_host/unit/unit_codes.hpp"
#include "firmware_host/unit/unit_types.hpp"
#include "sched/clock.hpp"
#include "vision/decoder.hpp"
#include "vision/motion_mask.hpp"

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
  std::uint64_t unaligned = 0;  // valid captures before a pass's first frame (a set starts there)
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
      const vision::DecodeOptions& options, OnSet on_set, const vision::MotionOptions& motion = {});
  // For a unit's plan and cameras (SimUnit or HardwareUnit; 8- or 16-bit as they read out).
  static std::expected<HiddenScanStream, std::string> forUnit(
      const PlanRunner& unit, const vision::DecodeOptions& options, OnSet on_set,
      const vision::MotionOptions& motion = {});

  // The capture's own work now; the set's heavier steps queued.
  void accept(const MatchedCapture& capture);
  // Runs queued steps, oldest first, while each fits before `until` on `clock` (a step's cost is
  // taken as the last of its kind, measured on that clock; on a clock that does not charge work
  // every step fits). A step that has waited kMostRunsWaited calls runs whenever `until` has
  // not passed.
  void runQueued(const sched::Clock& clock, sched::TimePoint until);
  // Every queued step.
  void runQueued();
  std::size_t queuedSteps() const { return steps_.size(); }
  // accept() and then every queued step: a set is handed on in the call that completes it.
  void consume(const MatchedCapture& capture);
  const HiddenScanCounters& counters() const { return counters_; }
  // The last decoder error (empty when none).
  const std::string& lastError() const { return last_error_; }

 private:
  // The motion check's state of one pair.
  struct Motion {
    cv::Mat prev_white, prev_black;  // the pair's last completed set's references
    cv::Mat white, black, first;     // this set's references and first code plane, as they come
    vision::NoiseModel noise;        // measured from them
    bool ready = false;              // all three are in: the checks run
    cv::Mat mask;                    // this set's pixels that changed
    cv::Mat changed;                 // references differ from the previous set's (CV_8U)
    bool any_changed = false;        // some pixel of `changed` is set
    struct Waiting {
      std::size_t index;
      cv::Mat image;
    };
    std::vector<Waiting> waiting;  // code captures that came before them
    // Code captures kept for the test of the changed pixels, which needs the set's decoded codes
    // (only while the set has changed pixels).
    std::vector<Waiting> kept;
  };
  struct Pair {
    Pair(vision::StreamingDecoder d, std::size_t frames)
        : decoder(std::move(d)), have(frames, false) {}
    vision::StreamingDecoder decoder;
    std::vector<bool> have;
    std::int64_t first = -1, last = -1;
    Motion motion;
    bool noise_queued = false;    // the set's references are in: its noise step is queued
    bool completing = false;      // the set is complete: its finish and hand-on are queued
    vision::DecodeResult result;  // the completed set's maps (reused from set to set)
    cv::Mat foot_col, foot_row;   // their footprints, for the changed pixels' tests
    cv::Rect changed_box;         // the rectangle around the changed pixels (Footprint step)
  };
  enum class StepKind : std::uint8_t {
    Noise,      // the camera's noise from the set's first code plane
    Change,     // the references' change since the pair's previous set
    Check,      // one code capture that waited for the noise, tested against the references
    Finish,     // the decoder's maps of the complete set
    Footprint,  // the code footprints the changed pixels' tests need
    Kept,       // one kept capture's test of the changed pixels
    HandOn,     // the motion mask applied, counters, on_set, the set cleared
  };
  static constexpr int kStepKinds = 7;
  static constexpr std::size_t kFirstPlane = SIZE_MAX;  // Check: the set's first code plane
  struct Step {
    StepKind kind;
    std::size_t pair;
    std::size_t item = 0;  // Check: which waiting capture (or kFirstPlane); Kept: which
  };
  // One decoder frame of a projector's set: for a code plane, its axis and stripeEdgeDistance.
  struct PlaneEdges {
    vision::Axis axis = vision::Axis::kCols;
    std::vector<float> distance;  // empty: not a code plane
  };
  HiddenScanStream() = default;
  void restart(Pair& p);
  void clearSet(Pair& p);  // the set's frames and motion state (not the decoder's)
  void checkMotion(std::size_t pair, std::size_t index, const cv::Mat& image);
  // The tests of one code capture, once the set's references and noise are in.
  void checkCode(Pair& p, std::size_t index, const cv::Mat& image);
  // One step; the steps it leads to go to the front of the queue, so that a set's completion
  // runs its steps in order.
  void runStep(const Step& step);
  void runFrontStep();
  // Every queued step of one pair, in order (before it takes its next set's capture).
  void runStepsOf(std::size_t pair);
  // The steps of the changed pixels' tests of a finished set, then its hand-on.
  std::vector<Step> motionSteps(std::size_t pair);
  // The motion mask applied to the set's maps; false when the set is not to be handed on.
  bool applyMotion(Pair& p);
  void handOn(std::size_t pair);
  std::size_t pairCamera(std::size_t pair) const {
    return pair / static_cast<std::size_t>(projectors_);
  }
  std::size_t pairProjector(std::size_t pair) const {
    return pair % static_cast<std::size_t>(projectors_);
  }

  int projectors_ = 0;
  std::int64_t cycle_ = 1;
  bool references_ = false;  // frames 0 and 1 of every set are white and black
  vision::MotionOptions motion_;
  std::vector<UnitCodeSet> codes_;              // per projector
  std::vector<std::vector<PlaneEdges>> edges_;  // per projector, per decoder frame
  std::vector<Pair> pairs_;                     // [camera * projectors + projector]
  std::deque<Step> steps_;
  std::array<sched::Nanos, kStepKinds> step_cost_{};  // the last of each kind, on the clock
  static constexpr int kMostRunsWaited = 8;
  int waited_runs_ = 0;  // runs the front step has waited for
  OnSet on_set_;
  HiddenScanCounters counters_;
  std::string last_error_;
};

}  // namespace procam::unit
