#pragma once
// A simple simulated light path for end-to-end tests of the renderer (the full simulated office
// is hw/sim's, which render may not include): each projector's drive image goes through its
// response and its lens (vision::CameraModel with distortion) onto the surface mesh; the eye sees,
// at each of its pixels, the first surface point along its ray, lit by the sum of the light of
// every projector that reaches that point unobstructed. The surface is a white diffuser without
// fall-off (what the renderer assumes when no attenuation map is set).
#include <vector>

#include <opencv2/core.hpp>

#include "render/renderer.hpp"
#include "tests/render/render_test_support.hpp"

namespace procam::render::test {

struct ViewerImage {
  cv::Mat linear;   // CV_64FC3 B, G, R linear light (sum over the projectors)
  cv::Mat srgb;     // CV_8UC3 BGR, sRGB-encoded (as desiredImage() is)
  cv::Mat covered;  // CV_8U 255 where the eye sees the surface and some projector lights it
};

// `drive`: per projector an 8-bit BGR drive image of its device size (Renderer::driveImage).
ViewerImage viewSurface(const RayCaster& caster, const PinholeView& eye,
                        const std::vector<ProjectorSetup>& projectors,
                        const std::vector<cv::Mat>& drive);

// PSNR in dB of `a` against `b` (8-bit, same size and type) over the pixels where mask != 0;
// the number of pixels used in `count`.
double psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask, long* count = nullptr);

}  // namespace procam::render::test
