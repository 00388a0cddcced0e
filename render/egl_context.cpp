#include "render/egl_context.hpp"

#include <EGL/eglext.h>
#include <GLES3/gl3.h>

#include <dlfcn.h>
#include <link.h>

#include <cstdio>
#include <cstring>
#include <string_view>
#include <vector>

namespace procam::render {
namespace {

std::string eglFailure(const char* call) {
  char code[16];
  std::snprintf(code, sizeof code, "0x%04X", static_cast<unsigned>(eglGetError()));
  return std::string("EGL: ") + call + " failed with error " + code;
}

bool hasExtension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + n, name)) {
    const bool starts = p == list || p[-1] == ' ';
    const bool ends = p[n] == ' ' || p[n] == '\0';
    if (starts && ends) return true;
  }
  return false;
}

// The surfaceless platform needs no window system at all; it is what a headless CI runner and
// the KMS-less bench machine have.
EGLDisplay openDisplay() {
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (hasExtension(client, "EGL_MESA_platform_surfaceless") &&
      hasExtension(client, "EGL_EXT_platform_base")) {
    auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
        eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_platform_display != nullptr) {
      EGLDisplay d =
          get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      if (d != EGL_NO_DISPLAY) return d;
    }
  }
  return eglGetDisplay(EGL_DEFAULT_DISPLAY);
}

// Mesa dlopens its driver (.../dri/<name>_dri.so; libgallium-<version>.so from Mesa 24 on) in
// eglInitialize and dlcloses it in eglTerminate. The driver keeps allocations for the process's
// life in its globals; once it is unmapped, LeakSanitizer finds those blocks unreferenced and
// reports them as leaks with frames it cannot name (the 112 bytes `make asan` stopped on, from
// llvmpipe's swrast_dri.so on Debian 12). Pinning the driver (RTLD_NODELETE on the loaded
// object) keeps it mapped until exit, so its memory stays reachable; it also spares a second
// context the reload of the driver and LLVM. The extra reference is never dropped on purpose.
void pinMesaDriver() {
  std::vector<std::string> names;
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void* out) {
        const std::string_view name = info->dlpi_name != nullptr ? info->dlpi_name : "";
        if ((name.find("/dri/") != std::string_view::npos && name.ends_with("_dri.so")) ||
            name.find("libgallium") != std::string_view::npos)
          static_cast<std::vector<std::string>*>(out)->emplace_back(name);
        return 0;
      },
      &names);
  // dlopen after the iteration: the loader's lock is held inside dl_iterate_phdr.
  for (const auto& n : names) dlopen(n.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
}

}  // namespace

std::expected<std::unique_ptr<EglContext>, std::string> EglContext::create() {
  std::unique_ptr<EglContext> ctx(new EglContext);
  ctx->display_ = openDisplay();
  if (ctx->display_ == EGL_NO_DISPLAY) return std::unexpected(eglFailure("eglGetDisplay"));
  EGLint major = 0, minor = 0;
  if (!eglInitialize(ctx->display_, &major, &minor)) {
    ctx->display_ = EGL_NO_DISPLAY;
    return std::unexpected(eglFailure("eglInitialize"));
  }
  pinMesaDriver();
  if (!eglBindAPI(EGL_OPENGL_ES_API)) return std::unexpected(eglFailure("eglBindAPI"));

  const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_ES3_BIT, EGL_SURFACE_TYPE,
                                   EGL_PBUFFER_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (!eglChooseConfig(ctx->display_, config_attribs, &config, 1, &count) || count < 1)
    return std::unexpected(eglFailure("eglChooseConfig (OpenGL ES 3, pbuffer)"));

  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 0,
                                    EGL_NONE};
  ctx->context_ = eglCreateContext(ctx->display_, config, EGL_NO_CONTEXT, context_attribs);
  if (ctx->context_ == EGL_NO_CONTEXT)
    return std::unexpected(eglFailure("eglCreateContext (OpenGL ES 3.0)"));

  // All rendering goes to framebuffer objects; a surface is only needed where the display
  // cannot make a context current without one.
  const char* display_ext = eglQueryString(ctx->display_, EGL_EXTENSIONS);
  if (!hasExtension(display_ext, "EGL_KHR_surfaceless_context")) {
    const EGLint pbuffer_attribs[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
    ctx->surface_ = eglCreatePbufferSurface(ctx->display_, config, pbuffer_attribs);
    if (ctx->surface_ == EGL_NO_SURFACE)
      return std::unexpected(eglFailure("eglCreatePbufferSurface"));
  }
  if (auto ok = ctx->makeCurrent(); !ok) return std::unexpected(ok.error());
  return ctx;
}

EglContext::~EglContext() {
  if (display_ == EGL_NO_DISPLAY) return;
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (surface_ != EGL_NO_SURFACE) eglDestroySurface(display_, surface_);
  if (context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, context_);
  eglTerminate(display_);
}

std::expected<void, std::string> EglContext::makeCurrent() const {
  if (!eglMakeCurrent(display_, surface_, surface_, context_))
    return std::unexpected(eglFailure("eglMakeCurrent"));
  return {};
}

std::string EglContext::rendererName() const {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(renderer ? renderer : "?") + " | " + (version ? version : "?");
}

}  // namespace procam::render
