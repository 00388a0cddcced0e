#include "firmware_host/display/display_gl_thread.hpp"

#include <EGL/egl.h>

#include "sched/simulated_clock.hpp"

namespace procam::unit {

std::expected<GlContextScope, std::string> GlContextScope::enter(
    const render::EglContext& context) {
  if (auto r = context.makeCurrent(); !r) return std::unexpected(r.error());
  GlContextScope scope;
  scope.active_ = true;
  return scope;
}

GlContextScope::~GlContextScope() {
  if (active_) releaseCurrentGlContext();
}

void releaseCurrentGlContext() {
  const EGLDisplay display = eglGetCurrentDisplay();
  if (display == EGL_NO_DISPLAY) return;
  // Unbinding flushes the context's queued commands; it cannot fail for a valid display.
  eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

std::expected<void, std::string> runGpuWork(
    const render::EglContext& context, std::mutex& mutex,
    const std::function<std::expected<void, std::string>()>& work) {
  std::lock_guard lock(mutex);
  auto gl = GlContextScope::enter(context);
  if (!gl) return std::unexpected("EGL: " + gl.error());
  sched::WallChargedScope gpu;
  return work();
}

}  // namespace procam::unit
