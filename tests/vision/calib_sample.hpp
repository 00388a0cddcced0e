#pragma once
// The shared sample (procam-calibration-sample, label data tests): its five board poses decoded
// once per test binary with the project's decoder, integer and sub-pixel, the camera calibrated
// from their boards; and the plate-flatness measure the plate tests use. The sample's code value c
// is projector coordinate 2c (two-pixel stripes, see the sample's README): a 2048x1536 code with
// step 2, 10 bits per axis.
#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "vision/calib_board.hpp"
#include "vision/calib_camera.hpp"
#include "vision/calib_projector.hpp"

namespace procam::vision::test {

inline constexpr int kSamplePoses = 5;
inline const cv::Size kSampleProjector(2048, 1536);

struct Sample {
  std::filesystem::path root;
  BoardSpec board;
  CameraCalibration camera;
  std::vector<DecodedView> integer, subpixel;
};

inline constexpr const char* kSampleFolder = "procam-calibration-sample";

// The sample under `root` decoded and its camera calibrated, or what is missing or unreadable
// (a folder, an image, a pose without its 42 frames).
std::expected<Sample, std::string> readSample(const std::filesystem::path& root);

// The sample in `shared`/datasets; nullopt when there is no shared folder or it holds no sample
// folder. A sample folder that is there but damaged or incomplete is an error: its tests must fail
// on it, not skip.
std::expected<std::optional<Sample>, std::string> readSharedSample(
    const std::optional<std::filesystem::path>& shared);

// readSharedSample(test::sharedDir()), read once per binary; nullptr: the test skips.
std::expected<const Sample*, std::string> loadSample();

// Plane fit by SVD: the RMS distance (mm) after one pass that drops gross decoding errors
// (> 10 mm from the first fit), their fraction, and optionally the RMS left about a quadric over
// the plane (what the quadric absorbs is smooth bending, not decoding noise).
double planeRms(const std::vector<cv::Vec3d>& pts, double* dropped_fraction,
                double* quadric_rms = nullptr);

}  // namespace procam::vision::test
