#pragma once
// Board-free scanning before a model exists: show one projector's coded sequence through a
// PlaneCapture (every other projector dark) and decode what each camera saw, giving per camera
// the projector column and row at every pixel. The surface model (surface_model.hpp) is built
// from these maps; rescans of the same sequence feed its sparse update and autocalibration.
//
// Motion (motion_mask.hpp): when the layout has white and black references, they are shown
// again after the codes, and a pixel whose references changed, or one of whose code captures
// lies outside them, is dropped from the maps (it saw two surfaces during its set). A pixel
// whose surface changes after its set, while the other projectors are scanned, is dropped by
// confirmScans at the end.
#include <expected>
#include <span>
#include <string>
#include <vector>

#include "firmware_host/unit/plane_capture.hpp"
#include "vision/decoder.hpp"
#include "vision/motion_mask.hpp"

namespace procam::unit {

struct ScanOptions {
  // The simulated 8-bit cameras see the dim floor far from a projector with white - black of
  // ~20 levels against ~1 level of noise (tests/hw/light_decode_test.cpp): OpenCV's default
  // shadow threshold of 40 would drop it. Sub-pixel coordinates: stripe centres alone quantise
  // to +-0.5 projector px, which is 1-2 mm of depth at the office's baselines.
  vision::DecodeOptions decode{.shadow_threshold = 10.0, .subpixel = true};
  // Two planes more a scan (the references again); off: the scan as it was, motion undetected.
  vision::MotionOptions motion{};
};

// One projector's scan: decoded maps for every camera of the capture, in camera order.
struct ProjectorScan {
  int projector = -1;
  std::vector<vision::DecodeResult> cameras;
  // Per camera: what the motion check dropped, and the references taken after the codes (the
  // state confirmScans compares the end of the scan with). Empty when the check was off.
  std::vector<vision::MotionCheck> motion;
  std::vector<cv::Mat> white_after, black_after;
  cv::Size projector_size;
};

// The default sequence for a projector of `size`: Gray-coded columns and rows, each bit as a
// pattern and complement pair, and the white/black references (which give the shadow mask).
std::expected<vision::CodeSpec, std::string> defaultScanCode(cv::Size projector_size);
inline constexpr const char* kDefaultScanLayout = "white, black, cols, rows";
// Half the planes: every bit against the white/black midpoint instead of its complement. For
// scans in visible light (the office's own light is low), where a capture is the cost.
inline constexpr const char* kFastScanLayout = "white, black, cols:plain, rows:plain";

// Projects every frame of `frames` (rendered from `spec`) on `projector` and decodes each
// camera's captures. Errors name the projector and what failed (capture, decode).
std::expected<ProjectorScan, std::string> scanProjector(PlaneCapture& capture, int projector,
                                                        const vision::CodeSpec& spec,
                                                        std::span<const vision::FrameTag> frames,
                                                        const ScanOptions& options = {});

// After every projector of a scan has shown its codes: each shows its white and black once more,
// and the pixels whose references changed since its own set are dropped from its maps (counted
// in MotionCheck::dropped_later), so the maps hold the office as it is at the end of the scan
// wherever anything moved in between. Scans without references after their codes are skipped.
std::expected<void, std::string> confirmScans(PlaneCapture& capture, std::span<ProjectorScan> scans,
                                              const ScanOptions& options = {});

}  // namespace procam::unit
