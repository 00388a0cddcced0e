#pragma once
// The display pipeline as the unit's frame maker: every projector's frame f for the viewer's
// gaze at that frame's start, as the units want them, CV_32SC1 slot words.
//
// Render and pack are split. A full render (DisplayPipeline::renderDrives: pass 1, pass 2 and
// the composite on the GPU) gives each projector's drive images; every frame then packs them on
// the CPU with that frame's code planes and dither phase (DisplayPipeline::packWords, bit-exact
// to the GPU's packer). The code planes change every frame, the picture only when the viewer
// moves or the display changes, so a full render happens
//   - on the first frame, and after invalidate() (new surface, content, pipeline);
//   - when `render_every` frames have passed since the last one;
//   - when the viewer's head moved `rerender_move_mm` or more from where it was drawn for (or
//     the gaze target moved), if that is set.
// Between renders the projectors show the last render's picture with fresh code planes: with a
// head-locked desktop that lags the walking viewer by up to the move threshold. Stereo keeps the
// drive images of each eye apart (a frame is packed only from its own eye's render).
//
// Two ways to run it. In the render task (render(), RunHooks::on_render, on the executive's
// worker thread, with the EGL context current there): each request makes every projector's words
// of one frame, by the rules above, and publishes them to a DisplayFrameHandoff, whose frame
// source the present task takes them from without waiting (display_frame_handoff.hpp); what
// procamd's run stage does. Or inline (operator(), a FrameSource itself): the first request of a
// frame makes it on the caller's thread, which must then be the EGL context's; for tests and
// tools that call it directly. Either way one thread at a time.
//
// Asynchronous drawing (FrameSourceOptions::async, the simulated job): the full renders and the
// display's changes (changeDisplay) run on a lane of their own (unit::SeatedLane: on the charged
// clock a core of their own, charged the GL calls' wall time), so the render task only packs.
// Each frame packs the last drawing finished by the frame's unit time with the frame's own code
// planes; a redraw asked for while one is in progress waits for it (the newest gaze then). A
// frame before the first drawing is not made (a counted repeat). The redraw latency, from the
// frame whose gaze a drawing is for to the first frame packed from it, is counted in frames.
#include <array>
#include <cstdint>
#include <expected>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "firmware_host/display/display_frame_handoff.hpp"
#include "firmware_host/display/display_pipeline.hpp"
#include "firmware_host/unit/seated_lane.hpp"
#include "firmware_host/unit/unit_types.hpp"
#include "render/egl_context.hpp"

namespace procam::unit {

struct FrameSourceOptions {
  std::int64_t render_every = 1;  // full renders at most this many frames apart (>= 1)
  double rerender_move_mm = 0;    // and when the head moved this far (0: the cadence alone)
  // Drawing on a lane of its own (all set) or inline (lane null).
  struct Async {
    SeatedLane* lane = nullptr;
    const render::EglContext* gl = nullptr;
    std::mutex* gl_mutex = nullptr;  // every thread that uses `gl` holds it meanwhile
    sched::Clock* clock = nullptr;   // the unit's: when a drawing becomes visible
  } async;
};

class DisplayFrameSource {
 public:
  // The viewer's gaze at a time; nullopt: no position (the frame fails, lastError() says so).
  using GazeAt = std::function<std::optional<Gaze>(sched::TimePoint)>;
  DisplayFrameSource(DisplayPipeline& display, GazeAt gaze, FrameSourceOptions options = {});

  // The words of r.projector in frame r.frame; empty (the projector repeats its last frame) when
  // the render failed or the request is out of range (lastError() says why).
  cv::Mat operator()(const FrameRequest& r);
  // The render task's side: makes every projector's words of r.frame (slots checked against the
  // display's plan) and publishes them to `out`. Fails, saying why, when the frame cannot be
  // made (no viewer position, a render error, another plan's slots); nothing is published then
  // and the present task repeats the projectors' last frame.
  std::expected<void, std::string> render(const RenderRequest& r, DisplayFrameHandoff& out);
  // The display changed (surface, content, test pattern, scanning is fine without): the next
  // frame renders in full.
  // Asynchronous: the last drawing is still packed until the new one is finished.
  void invalidate();
  // A rebuilt pipeline (after a recalibration); renders in full next. Asynchronous: call
  // finishDrawing() before the old pipeline goes.
  void setDisplay(DisplayPipeline& display) {
    display_ = &display;
    invalidate();
  }
  // Changes the display (a new surface, content): inline, or queued on the drawing lane before
  // the next drawing (GL current, charged as GPU work); the next frame asks for a full render.
  // Fails at once inline; asynchronously a failure comes back from a later render().
  std::expected<void, std::string> changeDisplay(
      std::function<std::expected<void, std::string>(DisplayPipeline&)> change);
  // Waits (on the clock) for the drawing lane's queued work: before the pipeline is replaced.
  void finishDrawing();
  // Draws the picture of `frame` (for the viewer at `start`) now, on the calling thread (the EGL
  // context's), before a run: its first frames then show it instead of waiting for a drawing.
  std::expected<void, std::string> prime(std::int64_t frame, sched::TimePoint start);
  const std::string& lastError() const { return error_; }

  // Full renders, by reason, and frames packed.
  struct Counts {
    std::uint64_t renders = 0;
    std::uint64_t renders_changed = 0;  // first frame, invalidate()
    std::uint64_t renders_cadence = 0;  // render_every reached
    std::uint64_t renders_moved = 0;    // the head moved rerender_move_mm
    std::uint64_t packs = 0;
    double render_s = 0, pack_s = 0;  // wall time in each (the run's report)
    // Asynchronous drawing: frames not made because nothing was drawn yet, and per drawing the
    // frames from its gaze's frame to the first frame packed from it.
    std::uint64_t before_first_drawing = 0;
    std::vector<std::int64_t> redraw_latency_frames;
  };
  // A copy under the drawing lane's lock (the lane adds its drawings' time).
  Counts counts() const;
  // The drawing last packed for an eye (mono: 0): the frame whose gaze it was drawn for, that
  // gaze, its drive images. Nullopt before the first. The render task's thread only (render()
  // replaces it).
  struct Shown {
    std::int64_t frame = -1;
    Gaze gaze;
    const std::vector<cv::Mat>* drive = nullptr;
  };
  std::optional<Shown> lastPacked(int eye) const;
  std::uint64_t renders() const { return counts_.renders; }

 private:
  struct Drawn {
    std::int64_t frame = -1;  // -1: nothing drawn
    Gaze gaze;
    std::vector<cv::Mat> drive;
  };
  bool makeFrame(std::int64_t frame, sched::TimePoint start);
  // A set of word buffers no one else holds any more (the hand-off, the projectors and the
  // office let theirs go), reused so that a frame is not written into fresh pages; fresh ones
  // when every set is still out.
  std::vector<cv::Mat> freeWordSet();
  bool asynchronous() const { return options_.async.lane != nullptr; }
  // Asynchronous side: takes a drawing finished by `now`, and posts one to the lane.
  void adoptFinishedDrawing(sched::TimePoint now);
  void postDrawing(const Gaze& gaze, std::int64_t frame);

  DisplayPipeline* display_;
  GazeAt gaze_;
  FrameSourceOptions options_;
  std::array<Drawn, 2> drives_;  // per eye (mono: [0])
  std::int64_t frame_ = -1;
  std::vector<cv::Mat> words_;
  // prime() makes and touches them on its thread: the first frames of a run would otherwise
  // write fresh pages of the worker's heap (several times a frame's packing on this VM).
  static constexpr std::size_t kWordSets = 12;
  std::vector<std::vector<cv::Mat>> word_sets_;
  std::string error_;
  Counts counts_;
  // Asynchronous drawing. The worker's side: whether a drawing is on its way, the display's
  // generation (invalidate() moves it on) and each eye's drawing's, the drawing last packed.
  bool in_flight_ = false;
  std::uint64_t generation_ = 0;
  std::array<std::uint64_t, 2> drawn_generation_{};
  std::array<std::int64_t, 2> last_packed_drawing_{-1, -1};
  // Handed back by the lane, under async_mu_.
  struct Finished {
    Drawn drawn;
    std::uint64_t generation = 0;
  };
  mutable std::mutex async_mu_;
  Stamped<std::optional<Finished>> finished_;
  std::string async_error_;
};

}  // namespace procam::unit
