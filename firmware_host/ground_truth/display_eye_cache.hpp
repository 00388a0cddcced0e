#pragma once
// The viewer's eye image, with the eye's geometry kept between images. A viewer probe takes a
// dozen eye images from one eye position (content, white and black fields, scanning off, the
// uncorrected baseline, each projector alone) that differ only in what the projectors show, and
// hw::sim::LightTransport::eyeImage casts every ray again for each (it has to: in general the eye
// moves). This cache casts once per eye and world state: per eye pixel the ambient term and, per
// projector, the mirror lighting the point and its factor (hw/sim/light_contribution.hpp, the
// light transport's own function); an image is then a look-up of the projectors' slot words.
// The sum is taken in the same order and precision as eyeImage, so the images are equal to it
// (tests/firmware_host/display_eye_cache_test.cpp checks that).
//
// Valid while the world's scene and devices are unchanged (their version counters) and the eye
// is the same; anything else casts again. The world's time is set to the frame's middle first,
// as viewFrame() does, so walking objects are where eyeImage would see them.
#include <cstdint>
#include <expected>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "hw/sim/light_transport.hpp"
#include "hw/sim/office_world.hpp"

namespace procam::unit {

class EyeImageCache {
 public:
  explicit EyeImageCache(hw::sim::OfficeWorld& world) : world_(world) {}

  // The eye image (CV_32F radiance, as LightTransport::eyeImage) of projector frame `frame` when
  // projector j shows words[j] (CV_32SC1 of its size, bit k = slot k; empty: dark, all mirrors
  // off), seen in the middle of the frame.
  std::expected<cv::Mat, std::string> image(const hw::sim::EyeView& eye,
                                            const std::vector<cv::Mat>& words, std::int64_t frame);
  // How often the rays were cast (tests and the run's report).
  std::uint64_t casts() const { return casts_; }

 private:
  bool sameEye(const hw::sim::EyeView& eye) const;
  void cast(const hw::sim::EyeView& eye);

  hw::sim::OfficeWorld& world_;
  bool valid_ = false;
  hw::sim::EyeView eye_;
  std::uint64_t scene_version_ = 0, device_version_ = 0;
  std::size_t projectors_ = 0;
  std::vector<std::uint8_t> hit_;     // per eye pixel: the ray hit a surface
  std::vector<double> ambient_;       // per eye pixel: ambient x albedo
  std::vector<std::int32_t> mirror_;  // [p * projectors + j]: lighting mirror, -1 none
  std::vector<float> factor_;         // [p * projectors + j]: its contribution's factor
  std::uint64_t casts_ = 0;
};

}  // namespace procam::unit
