#pragma once
// The display pipeline as the simulated unit's FrameSource (sim_unit.hpp): the present task asks
// projector by projector for frame f; the first request of a frame renders every projector's
// frame for the viewer's gaze at that frame's start, the others take theirs from that render.
// Frames are handed over as the SimUnit wants them, CV_32SC1 slot words (rendererFrameWords of
// the renderer's CV_8UC4). The frame source runs on the executive's real-time thread: run the
// SimUnit on the thread the EGL context is current on.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "firmware_host/unit/display_pipeline.hpp"
#include "firmware_host/unit/sim_unit.hpp"

namespace procam::unit {

class DisplayFrameSource {
 public:
  using GazeAt = std::function<Gaze(sched::TimePoint)>;
  DisplayFrameSource(DisplayPipeline& display, GazeAt gaze) : display_(display), gaze_(gaze) {}

  // The words of r.projector in frame r.frame; empty (the projector repeats its last frame) when
  // the render failed or the request is out of range (lastError() says why).
  cv::Mat operator()(const FrameRequest& r);
  const std::string& lastError() const { return error_; }
  std::uint64_t renders() const { return renders_; }

 private:
  DisplayPipeline& display_;
  GazeAt gaze_;
  std::int64_t frame_ = -1;
  std::vector<cv::Mat> words_;
  std::string error_;
  std::uint64_t renders_ = 0;
};

}  // namespace procam::unit
