#pragma once
// KMS scanout rendered by the GPU: a GBM surface on the chosen connector and mode, an EGL display
// and OpenGL ES 2 context on it, and page flips at vertical blank. The renderer draws into the
// current context and calls swap(); present() is the Scanout path for a CPU-packed frame (it
// uploads the frame as a texture and a fragment shader spreads planes over R, G, B in the
// controller's plane order). Every EGL, GBM and DRM object is released with the output.
#include <memory>
#include <string>

#include "drivers/kms_scanout.hpp"
#include "drivers/scanout.hpp"

namespace procam::drivers {

class KmsEglOutput final : public Scanout {
 public:
  static Result<std::unique_ptr<KmsEglOutput>> open(const KmsConfig& config);
  ~KmsEglOutput() override;
  KmsEglOutput(const KmsEglOutput&) = delete;
  KmsEglOutput& operator=(const KmsEglOutput&) = delete;

  // Makes the output's context current on the calling thread (the render thread).
  Result<void> makeCurrent();
  // Shows what was drawn since the last swap at the next vertical blank.
  Result<Presented> swap(sched::Nanos timeout);

  Result<Presented> present(const PackedFrameView& frame, sched::Nanos timeout) override;
  std::uint32_t width() const override;
  std::uint32_t height() const override;
  double refreshHz() const override;
  std::string describe() const override;

  struct Impl;

 private:
  explicit KmsEglOutput(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace procam::drivers
