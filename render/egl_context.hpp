#pragma once
// One headless EGL display and OpenGL ES 3.0 context for all of a unit's projectors (they are
// viewports of this one context). Surfaceless (EGL_MESA_platform_surfaceless) where the platform
// offers it, so it runs without a display server and on Mesa's llvmpipe in CI; otherwise the
// default display with a 1x1 pbuffer. The context is made current on the creating thread.
// One per process at a time: EGL displays are process-wide and eglTerminate ends every context
// on that display.
#include <EGL/egl.h>

#include <expected>
#include <memory>
#include <string>

namespace procam::render {

class EglContext {
 public:
  // Fails with a message naming the EGL call and its error code.
  static std::expected<std::unique_ptr<EglContext>, std::string> create();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  // Makes the context current on the calling thread (a context is current on one thread at a time).
  std::expected<void, std::string> makeCurrent() const;
  // "llvmpipe (LLVM 15...) | OpenGL ES 3.2 Mesa ..." for logs and benchmark reports.
  std::string rendererName() const;
  bool surfaceless() const { return surface_ == EGL_NO_SURFACE; }

 private:
  EglContext() = default;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  EGLSurface surface_ = EGL_NO_SURFACE;
};

}  // namespace procam::render
