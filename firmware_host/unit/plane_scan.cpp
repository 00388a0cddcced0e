#include "firmware_host/unit/plane_scan.hpp"

namespace procam::unit {

std::expected<vision::CodeSpec, std::string> defaultScanCode(cv::Size projector_size) {
  return vision::CodeSpec::make(
      {.proj_width = projector_size.width, .proj_height = projector_size.height});
}

std::expected<ProjectorScan, std::string> scanProjector(PlaneCapture& capture, int projector,
                                                        const vision::CodeSpec& spec,
                                                        std::span<const vision::FrameTag> frames,
                                                        const ScanOptions& options) {
  const std::string what = "scan of projector " + std::to_string(projector);
  if (frames.empty()) return std::unexpected(what + ": the sequence has no frames");
  const std::vector<cv::Mat> planes = vision::renderSequence(spec, frames);
  auto shots = capture.capturePlanes(projector, planes);
  if (!shots) return std::unexpected(what + ": " + shots.error());
  if (shots->size() != planes.size())
    return std::unexpected(what + ": " + std::to_string(shots->size()) + " captures for " +
                           std::to_string(planes.size()) + " planes");
  ProjectorScan scan;
  scan.projector = projector;
  const int cameras = capture.cameraCount();
  std::vector<cv::Mat> per_camera(planes.size());
  for (int c = 0; c < cameras; ++c) {
    for (std::size_t i = 0; i < planes.size(); ++i) {
      const auto& row = (*shots)[i];
      if (static_cast<int>(row.size()) != cameras)
        return std::unexpected(what + ": plane " + std::to_string(i) + " has " +
                               std::to_string(row.size()) + " camera images, expected " +
                               std::to_string(cameras));
      per_camera[i] = row[static_cast<std::size_t>(c)];
    }
    auto maps = vision::decode(spec, frames, per_camera, options.decode);
    if (!maps) return std::unexpected(what + ", camera " + std::to_string(c) + ": " + maps.error());
    scan.cameras.push_back(std::move(*maps));
  }
  return scan;
}

}  // namespace procam::unit
