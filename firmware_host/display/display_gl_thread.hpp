#pragma once
// The EGL context on the thread that draws, for one scope. procamd's run stage draws in the
// render task, on the executive's worker thread (a thread that lives for one run), and between
// runs on the job's own thread; a context is current on one thread at a time (eglMakeCurrent
// fails with EGL_BAD_ACCESS while another thread holds it, and a thread that ends holding it
// leaves it bound). So the job's thread lets the context go before the run and takes it back
// after, and the render task takes it for each frame it makes and lets it go at the end.
#include <expected>
#include <functional>
#include <mutex>
#include <string>

#include "render/egl_context.hpp"

namespace procam::unit {

class GlContextScope {
 public:
  // Makes `context` current on the calling thread until the scope ends; fails naming the EGL
  // call and error.
  static std::expected<GlContextScope, std::string> enter(const render::EglContext& context);
  GlContextScope(GlContextScope&& other) noexcept : active_(other.active_) {
    other.active_ = false;
  }
  GlContextScope& operator=(GlContextScope&&) = delete;
  ~GlContextScope();  // releases the context from this thread

 private:
  GlContextScope() = default;
  bool active_ = false;
};

// Releases whatever EGL context is current on the calling thread (a no-op when none is).
void releaseCurrentGlContext();

// Runs `work` as GPU work on the calling thread: holding `mutex` (every thread that shares the
// context holds it while the context is current), with `context` current, and charged its wall
// time on a charged simulated clock (sched::WallChargedScope). Fails with EGL's error or the
// work's.
std::expected<void, std::string> runGpuWork(
    const render::EglContext& context, std::mutex& mutex,
    const std::function<std::expected<void, std::string>()>& work);

}  // namespace procam::unit
