#pragma once
// How much light a projector gives for a drive level (its measured response), so blending and
// attenuation can work in linear light and undo the response at the end (the seed's de-gamma).
// The table holds relative light at evenly spaced drive levels from 0 to 1, increasing.
#include <expected>
#include <string>
#include <vector>

namespace procam::render {

class ProjectorResponse {
 public:
  // Equal-time bit planes: light is the fraction of display planes lit (the default in pattern
  // mode, where the DLP integrates binary planes).
  static ProjectorResponse linear();
  // A video-mode projector with a power-law response (light = drive^gamma).
  static ProjectorResponse gamma(double exponent);
  // Measured: light at drive i/(n-1), n >= 2; normalised to end at 1. Refused unless increasing
  // (a flat step cannot be inverted).
  static std::expected<ProjectorResponse, std::string> measured(std::vector<float> light);

  float light(float drive) const;
  float drive(float light) const;
  // drive(i/(n-1)) for i in [0, n): the table the composite pass interpolates on the GPU.
  std::vector<float> inverseTable(int n) const;

 private:
  std::vector<float> light_;
};

}  // namespace procam::render
