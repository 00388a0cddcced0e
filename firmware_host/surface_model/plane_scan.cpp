#include "firmware_host/surface_model/plane_scan.hpp"

#include <algorithm>
#include <optional>

namespace procam::unit {
namespace {

std::optional<std::size_t> indexOf(std::span<const vision::FrameTag> frames,
                                   vision::FrameRole role) {
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (frames[i].role == role) return i;
  return std::nullopt;
}

std::size_t decodedPixels(const vision::DecodeResult& r) {
  return r.mask.empty() ? 0 : static_cast<std::size_t>(cv::countNonZero(r.mask));
}

}  // namespace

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
  std::vector<cv::Mat> planes = vision::renderSequence(spec, frames);
  const std::size_t n = planes.size();
  const auto iw = indexOf(frames, vision::FrameRole::kWhite);
  const auto ib = indexOf(frames, vision::FrameRole::kBlack);
  // The references once more after the codes: the two ends of the set, compared.
  const bool check = options.motion.enabled && iw && ib;
  if (check) {
    planes.push_back(planes[*iw]);
    planes.push_back(planes[*ib]);
  }
  auto shots = capture.capturePlanes(projector, planes);
  if (!shots) return std::unexpected(what + ": " + shots.error());
  if (shots->size() != planes.size())
    return std::unexpected(what + ": " + std::to_string(shots->size()) + " captures for " +
                           std::to_string(planes.size()) + " planes");
  ProjectorScan scan;
  scan.projector = projector;
  scan.projector_size = spec.projectorSize();
  const int cameras = capture.cameraCount();
  std::vector<cv::Mat> per_camera(n);
  for (int c = 0; c < cameras; ++c) {
    const auto cam = static_cast<std::size_t>(c);
    for (std::size_t i = 0; i < planes.size(); ++i) {
      const auto& row = (*shots)[i];
      if (static_cast<int>(row.size()) != cameras)
        return std::unexpected(what + ": plane " + std::to_string(i) + " has " +
                               std::to_string(row.size()) + " camera images, expected " +
                               std::to_string(cameras));
    }
    for (std::size_t i = 0; i < n; ++i) per_camera[i] = (*shots)[i][cam];
    auto maps = vision::decode(spec, frames, per_camera, options.decode);
    if (!maps) return std::unexpected(what + ", camera " + std::to_string(c) + ": " + maps.error());
    if (check) {
      const cv::Mat& white = per_camera[*iw];
      const cv::Mat& black = per_camera[*ib];
      const cv::Mat& white_after = (*shots)[n][cam];
      const cv::Mat& black_after = (*shots)[n + 1][cam];
      vision::MotionCheck m;
      m.checked = true;
      m.decoded = decodedPixels(*maps);
      // The noise from the first code plane against the references two frames before it: the
      // two ends of the set are 0.4 s apart, time enough for a walking person to fill whole
      // level bins with changed pixels (the fit would then take their change for noise).
      const auto code = std::find_if(frames.begin(), frames.end(), [](const vision::FrameTag& t) {
        return t.role == vision::FrameRole::kPattern || t.role == vision::FrameRole::kComplement;
      });
      m.noise = code != frames.end()
                    ? vision::estimateNoiseFromCode(
                          per_camera[static_cast<std::size_t>(code - frames.begin())], white, black)
                    : vision::estimateNoise(white, white_after, black, black_after);
      cv::Mat mask;
      vision::markReferenceChange(white, black, white_after, black_after, m.noise, options.motion,
                                  mask);
      for (std::size_t i = 0; i < n; ++i)
        if (i != *iw && i != *ib)
          vision::markOutsideReferences(per_camera[i], white, black, m.noise, options.motion, mask);
      m.flagged = mask.empty() ? 0 : static_cast<std::size_t>(cv::countNonZero(mask));
      m.dropped = vision::applyMotionMask(mask, *maps);
      scan.motion.push_back(m);
      scan.white_after.push_back(white_after);
      scan.black_after.push_back(black_after);
    }
    scan.cameras.push_back(std::move(*maps));
  }
  return scan;
}

std::expected<void, std::string> confirmScans(PlaneCapture& capture, std::span<ProjectorScan> scans,
                                              const ScanOptions& options) {
  if (!options.motion.enabled) return {};
  for (ProjectorScan& s : scans) {
    const std::size_t cameras = s.cameras.size();
    if (s.white_after.size() != cameras || s.motion.size() != cameras || cameras == 0) continue;
    const std::string what = "end-of-scan references of projector " + std::to_string(s.projector);
    const std::vector<cv::Mat> planes{cv::Mat(s.projector_size, CV_8UC1, cv::Scalar(255)),
                                      cv::Mat::zeros(s.projector_size, CV_8UC1)};
    auto shots = capture.capturePlanes(s.projector, planes);
    if (!shots) return std::unexpected(what + ": " + shots.error());
    if (shots->size() != 2 || (*shots)[0].size() != cameras || (*shots)[1].size() != cameras)
      return std::unexpected(what + ": expected 2 planes of " + std::to_string(cameras) +
                             " camera images");
    for (std::size_t c = 0; c < cameras; ++c) {
      cv::Mat mask;
      vision::markReferenceChange(s.white_after[c], s.black_after[c], (*shots)[0][c],
                                  (*shots)[1][c], s.motion[c].noise, options.motion, mask);
      const std::size_t dropped = vision::applyMotionMask(mask, s.cameras[c]);
      s.motion[c].dropped_later += dropped;
      // The state the maps now stand for (a later confirmation compares with it).
      s.white_after[c] = (*shots)[0][c];
      s.black_after[c] = (*shots)[1][c];
    }
  }
  return {};
}

}  // namespace procam::unit
