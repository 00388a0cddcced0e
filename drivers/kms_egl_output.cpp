#include "drivers/kms_egl_output.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GLES2/gl2.h>
#include <gbm.h>
#include <xf86drm.h>
#include <xf86drmMode.h>

#include <cerrno>
#include <cstdio>

#include "drivers/kms_device.hpp"

namespace procam::drivers {
namespace {

std::string eglText(const char* call) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s failed (EGL error 0x%04X)", call, eglGetError());
  return buf;
}

// The framebuffer of a GBM buffer object, made once and destroyed with the bo.
struct BoFb {
  int fd;
  std::uint32_t fb;
};

Result<std::uint32_t> fbFor(int fd, gbm_bo* bo, const std::string& where) {
  if (auto* cached = static_cast<BoFb*>(gbm_bo_get_user_data(bo))) return cached->fb;
  const std::uint32_t handles[4] = {gbm_bo_get_handle(bo).u32, 0, 0, 0};
  const std::uint32_t pitches[4] = {gbm_bo_get_stride(bo), 0, 0, 0};
  const std::uint32_t offsets[4] = {0, 0, 0, 0};
  std::uint32_t fb = 0;
  if (drmModeAddFB2(fd, gbm_bo_get_width(bo), gbm_bo_get_height(bo), gbm_bo_get_format(bo), handles,
                    pitches, offsets, &fb, 0) != 0)
    return fail(ErrorCode::Io, where + ": AddFB2 for a GBM buffer: " + errnoText(errno));
  gbm_bo_set_user_data(bo, new BoFb{fd, fb}, [](gbm_bo*, void* data) {
    auto* b = static_cast<BoFb*>(data);
    drmModeRmFB(b->fd, b->fb);
    delete b;
  });
  return fb;
}

constexpr const char* kVertex = R"(
attribute vec2 pos;
varying vec2 uv;
void main() {
  uv = vec2(pos.x * 0.5 + 0.5, 0.5 - pos.y * 0.5);
  gl_Position = vec4(pos, 0.0, 1.0);
}
)";

// The packed frame arrives as RGB bytes: r = planes 0-7, g = 8-15, b = 16-23. `route` moves each
// byte to the video channel the controller reads those planes from.
constexpr const char* kFragment = R"(
precision mediump float;
varying vec2 uv;
uniform sampler2D packed;
uniform mat3 route;
void main() { gl_FragColor = vec4(route * texture2D(packed, uv).rgb, 1.0); }
)";

}  // namespace

struct KmsEglOutput::Impl {
  kms::Output out;
  PlaneOrder order;
  gbm_device* gbm = nullptr;
  gbm_surface* surface = nullptr;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  EGLSurface egl_surface = EGL_NO_SURFACE;
  gbm_bo* shown = nullptr;  // on screen now
  bool crtc_set = false;
  std::uint64_t frames = 0;
  kms::FlipEvent flip;
  GLuint program = 0, texture = 0, vbo = 0;

  std::string where() const { return out.card.path() + " " + out.connector_name + " (EGL)"; }

  ~Impl() {
    if (display != EGL_NO_DISPLAY) {
      eglMakeCurrent(display, egl_surface, egl_surface, context);
      if (texture) glDeleteTextures(1, &texture);
      if (vbo) glDeleteBuffers(1, &vbo);
      if (program) glDeleteProgram(program);
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      if (egl_surface != EGL_NO_SURFACE) eglDestroySurface(display, egl_surface);
      if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
      eglTerminate(display);
    }
    if (shown) gbm_surface_release_buffer(surface, shown);
    if (surface) gbm_surface_destroy(surface);
    if (gbm) gbm_device_destroy(gbm);
  }

  Result<void> buildProgram() {
    auto compile = [&](GLenum type, const char* src) -> Result<GLuint> {
      GLuint s = glCreateShader(type);
      glShaderSource(s, 1, &src, nullptr);
      glCompileShader(s);
      GLint ok = 0;
      glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
      if (!ok) {
        char log[512];
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        glDeleteShader(s);
        return fail(ErrorCode::Io, where() + ": shader: " + log);
      }
      return s;
    };
    auto vs = compile(GL_VERTEX_SHADER, kVertex);
    if (!vs) return std::unexpected(vs.error());
    auto fs = compile(GL_FRAGMENT_SHADER, kFragment);
    if (!fs) return std::unexpected(fs.error());
    program = glCreateProgram();
    glAttachShader(program, *vs);
    glAttachShader(program, *fs);
    glBindAttribLocation(program, 0, "pos");
    glLinkProgram(program);
    glDeleteShader(*vs);
    glDeleteShader(*fs);
    GLint ok = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) return fail(ErrorCode::Io, where() + ": shader program did not link");
    const GLfloat tri[] = {-1, -1, 3, -1, -1, 3};  // one triangle covering the screen
    glGenBuffers(1, &vbo);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, sizeof tri, tri, GL_STATIC_DRAW);
    glGenTextures(1, &texture);
    glBindTexture(GL_TEXTURE_2D, texture);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, static_cast<GLsizei>(out.mode.hdisplay),
                 static_cast<GLsizei>(out.mode.vdisplay), 0, GL_RGB, GL_UNSIGNED_BYTE, nullptr);
    // Column-major: column j is where input byte j goes.
    GLfloat route[9] = {};
    const Channel dest[3] = {order.planes_0_7, order.planes_8_15, order.planes_16_23};
    for (int j = 0; j < 3; ++j) {
      const int row = dest[j] == Channel::Red ? 0 : dest[j] == Channel::Green ? 1 : 2;
      route[j * 3 + row] = 1.0f;
    }
    glUseProgram(program);
    glUniformMatrix3fv(glGetUniformLocation(program, "route"), 1, GL_FALSE, route);
    glUniform1i(glGetUniformLocation(program, "packed"), 0);
    return {};
  }
};

Result<std::unique_ptr<KmsEglOutput>> KmsEglOutput::open(const KmsConfig& config) {
  auto out = kms::openOutput(config.card, config.connector, config.mode);
  if (!out) return std::unexpected(out.error());
  auto d = std::make_unique<Impl>();
  d->out = std::move(*out);
  d->order = config.order;
  const std::uint32_t w = d->out.mode.hdisplay, h = d->out.mode.vdisplay;
  d->gbm = gbm_create_device(d->out.card.fd());
  if (!d->gbm) return fail(ErrorCode::Unsupported, d->where() + ": gbm_create_device failed");
  d->surface = gbm_surface_create(d->gbm, w, h, GBM_FORMAT_XRGB8888,
                                  GBM_BO_USE_SCANOUT | GBM_BO_USE_RENDERING);
  if (!d->surface) return fail(ErrorCode::Unsupported, d->where() + ": gbm_surface_create failed");
  d->display = eglGetPlatformDisplay(EGL_PLATFORM_GBM_KHR, d->gbm, nullptr);
  if (d->display == EGL_NO_DISPLAY || !eglInitialize(d->display, nullptr, nullptr))
    return fail(ErrorCode::Unsupported, d->where() + ": " + eglText("eglInitialize"));
  if (!eglBindAPI(EGL_OPENGL_ES_API))
    return fail(ErrorCode::Unsupported, d->where() + ": " + eglText("eglBindAPI"));
  const EGLint attrs[] = {
      EGL_SURFACE_TYPE,    EGL_WINDOW_BIT,     EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
      EGL_RENDERABLE_TYPE, EGL_OPENGL_ES2_BIT, EGL_NONE};
  EGLConfig configs[64];
  EGLint n = 0;
  eglChooseConfig(d->display, attrs, configs, 64, &n);
  EGLConfig chosen = nullptr;
  for (EGLint i = 0; i < n && !chosen; ++i) {
    EGLint id = 0;
    // The config must render in the surface's own format.
    if (eglGetConfigAttrib(d->display, configs[i], EGL_NATIVE_VISUAL_ID, &id) &&
        static_cast<std::uint32_t>(id) == GBM_FORMAT_XRGB8888)
      chosen = configs[i];
  }
  if (!chosen) return fail(ErrorCode::Unsupported, d->where() + ": no EGL config for XRGB8888");
  const EGLint ctx_attrs[] = {EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE};
  d->context = eglCreateContext(d->display, chosen, EGL_NO_CONTEXT, ctx_attrs);
  if (d->context == EGL_NO_CONTEXT)
    return fail(ErrorCode::Unsupported, d->where() + ": " + eglText("eglCreateContext"));
  d->egl_surface = eglCreateWindowSurface(
      d->display, chosen, reinterpret_cast<EGLNativeWindowType>(d->surface), nullptr);
  if (d->egl_surface == EGL_NO_SURFACE)
    return fail(ErrorCode::Unsupported, d->where() + ": " + eglText("eglCreateWindowSurface"));
  if (!eglMakeCurrent(d->display, d->egl_surface, d->egl_surface, d->context))
    return fail(ErrorCode::Io, d->where() + ": " + eglText("eglMakeCurrent"));
  if (auto p = d->buildProgram(); !p) return std::unexpected(p.error());
  return std::unique_ptr<KmsEglOutput>(new KmsEglOutput(std::move(d)));
}

KmsEglOutput::KmsEglOutput(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
KmsEglOutput::~KmsEglOutput() = default;

std::uint32_t KmsEglOutput::width() const {
  return impl_->out.mode.hdisplay;
}
std::uint32_t KmsEglOutput::height() const {
  return impl_->out.mode.vdisplay;
}
double KmsEglOutput::refreshHz() const {
  return impl_->out.mode_info.refresh_hz;
}
std::string KmsEglOutput::describe() const {
  return impl_->where() + " " + impl_->out.mode_info.name;
}

Result<void> KmsEglOutput::makeCurrent() {
  Impl& d = *impl_;
  if (!eglMakeCurrent(d.display, d.egl_surface, d.egl_surface, d.context))
    return fail(ErrorCode::Io, d.where() + ": " + eglText("eglMakeCurrent"));
  return {};
}

Result<Presented> KmsEglOutput::swap(sched::Nanos timeout) {
  Impl& d = *impl_;
  if (!eglSwapBuffers(d.display, d.egl_surface))
    return fail(ErrorCode::Io, d.where() + ": " + eglText("eglSwapBuffers"));
  gbm_bo* bo = gbm_surface_lock_front_buffer(d.surface);
  if (!bo) return fail(ErrorCode::Io, d.where() + ": gbm_surface_lock_front_buffer failed");
  auto fb = fbFor(d.out.card.fd(), bo, d.where());
  if (!fb) {
    gbm_surface_release_buffer(d.surface, bo);
    return std::unexpected(fb.error());
  }
  const int fd = d.out.card.fd();
  Presented p;
  if (!d.crtc_set) {
    if (drmModeSetCrtc(fd, d.out.crtc_id, *fb, 0, 0, &d.out.connector_id, 1, &d.out.mode) != 0) {
      gbm_surface_release_buffer(d.surface, bo);
      return fail(ErrorCode::Io, d.where() + ": SetCrtc: " + errnoText(errno));
    }
    d.crtc_set = true;
    drmVBlank vb{};
    vb.request.type = static_cast<drmVBlankSeqType>(DRM_VBLANK_RELATIVE);
    vb.request.sequence = 1;
    drmWaitVBlank(fd, &vb);
    p = Presented{d.frames, vb.reply.sequence,
                  sched::atNanos(static_cast<std::int64_t>(vb.reply.tval_sec) * 1'000'000'000 +
                                 static_cast<std::int64_t>(vb.reply.tval_usec) * 1'000)};
  } else {
    if (drmModePageFlip(fd, d.out.crtc_id, *fb, DRM_MODE_PAGE_FLIP_EVENT, &d.flip) != 0) {
      gbm_surface_release_buffer(d.surface, bo);
      return fail(ErrorCode::Io, d.where() + ": PageFlip: " + errnoText(errno));
    }
    if (auto w = kms::waitFlip(fd, &d.flip, timeout, d.where()); !w) {
      gbm_surface_release_buffer(d.surface, bo);
      return std::unexpected(w.error());
    }
    p = Presented{d.frames, d.flip.sequence, d.flip.at};
  }
  // The previous front buffer left the screen: GBM may render into it again.
  if (d.shown) gbm_surface_release_buffer(d.surface, d.shown);
  d.shown = bo;
  ++d.frames;
  return p;
}

Result<Presented> KmsEglOutput::present(const PackedFrameView& f, sched::Nanos timeout) {
  Impl& d = *impl_;
  if (f.width != width() || f.height != height() || f.stride != f.width * 3 ||
      f.pixels.size() < std::size_t{f.stride} * f.height)
    return fail(ErrorCode::InvalidArgument,
                describe() + ": packed frame " + std::to_string(f.width) + "x" +
                    std::to_string(f.height) + " stride " + std::to_string(f.stride) +
                    ": expected " + std::to_string(width()) + "x" + std::to_string(height()) +
                    " with rows of exactly 3 bytes a pixel");
  if (auto m = makeCurrent(); !m) return std::unexpected(m.error());
  glViewport(0, 0, static_cast<GLsizei>(width()), static_cast<GLsizei>(height()));
  glUseProgram(d.program);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, d.texture);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, static_cast<GLsizei>(f.width),
                  static_cast<GLsizei>(f.height), GL_RGB, GL_UNSIGNED_BYTE, f.pixels.data());
  glBindBuffer(GL_ARRAY_BUFFER, d.vbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  if (GLenum e = glGetError(); e != GL_NO_ERROR)
    return fail(ErrorCode::Io,
                d.where() + ": GL error " + std::to_string(e) + " drawing the frame");
  return swap(timeout);
}

}  // namespace procam::drivers
