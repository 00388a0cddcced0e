#pragma once
// Scanout through KMS (libdrm): a connector and mode chosen by name, two dumb buffers, the first
// frame by drmModeSetCrtc and every later one by a page flip at the next vertical blank, whose
// completion event carries the vblank counter and the time (CLOCK_MONOTONIC where the driver has
// DRM_CAP_TIMESTAMP_MONOTONIC, which is checked). Packed frames are spread over R, G, B on the CPU
// (packedRowToXrgb); GPU rendering goes through KmsEglOutput (kms_egl_output.hpp) instead.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "drivers/scanout.hpp"

namespace procam::drivers {

struct KmsConfig {
  std::string card;       // "/dev/dri/card0"; empty: the first card with the connector
  std::string connector;  // "HDMI-A-1"; empty: the first connected one
  std::string mode;       // see selectMode(); empty: the preferred mode
  PlaneOrder order;
};

struct KmsConnectorInfo {
  std::string card, name;
  bool connected = false;
  std::vector<DisplayModeInfo> modes;
};
// Every connector of every /dev/dri/card* (for `procam devices`); problems as text.
std::vector<KmsConnectorInfo> listKmsConnectors(std::vector<std::string>* problems);

class KmsScanout final : public Scanout {
 public:
  static Result<std::unique_ptr<KmsScanout>> open(const KmsConfig& config);
  ~KmsScanout() override;
  KmsScanout(const KmsScanout&) = delete;
  KmsScanout& operator=(const KmsScanout&) = delete;

  Result<Presented> present(const PackedFrameView& frame, sched::Nanos timeout) override;
  std::uint32_t width() const override;
  std::uint32_t height() const override;
  double refreshHz() const override;
  std::string describe() const override;

  struct Impl;

 private:
  explicit KmsScanout(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace procam::drivers
