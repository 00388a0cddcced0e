#include "firmware_host/display/display_gl_thread.hpp"

#include <EGL/egl.h>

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

}  // namespace procam::unit
