#pragma once
// Keeps scanning while the unit displays: every valid capture of a pattern or reference slot goes
// to the streaming decoder of its (camera, projector) pair; when that pair's code set is complete
// the decoded maps are handed on and the decoder starts the next set. Invalid captures are
// rejected and counted, never decoded. A set spans less than one plan cycle: a frame the set
// already has (the last pass lost one of its captures) or a capture a whole cycle after the
// set's first frame starts the set over, so a set holds each code frame once, all from the
// cycle's length of frames before it completed (its end may be the previous pass's tail).
#include <cstdint>
#include <expected>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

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
};

class HiddenScanStream {
 public:
  using OnSet = std::function<void(const DecodedSet&)>;
  // camera_sizes / projector_sizes in the unit's order; `cycle_frames` the plan's cycle length.
  static std::expected<HiddenScanStream, std::string> create(
      const std::vector<cv::Size>& camera_sizes, const std::vector<cv::Size>& projector_sizes,
      int code_patterns, bool references, std::int64_t cycle_frames, int depth,
      const vision::DecodeOptions& options, OnSet on_set);
  // For a SimUnit's plan and cameras (8- or 16-bit as the sensors read out).
  static std::expected<HiddenScanStream, std::string> forUnit(SimUnit& unit,
                                                              const vision::DecodeOptions& options,
                                                              OnSet on_set);

  void consume(const MatchedCapture& capture);
  const HiddenScanCounters& counters() const { return counters_; }
  // The last decoder error (empty when none).
  const std::string& lastError() const { return last_error_; }

 private:
  struct Pair {
    vision::StreamingDecoder decoder;
    std::vector<bool> have;
    std::int64_t first = -1, last = -1;
  };
  HiddenScanStream() = default;
  void restart(Pair& p);

  int projectors_ = 0;
  std::int64_t cycle_ = 1;
  std::vector<UnitCodeSet> codes_;  // per projector
  std::vector<Pair> pairs_;         // [camera * projectors + projector]
  vision::DecodeResult result_;
  OnSet on_set_;
  HiddenScanCounters counters_;
  std::string last_error_;
};

}  // namespace procam::unit
