#include "render/projector_response.hpp"

#include <algorithm>
#include <cmath>

namespace procam::render {

ProjectorResponse ProjectorResponse::linear() {
  ProjectorResponse r;
  r.light_ = {0.0f, 1.0f};
  return r;
}

ProjectorResponse ProjectorResponse::gamma(double exponent) {
  ProjectorResponse r;
  constexpr int kSamples = 1024;
  r.light_.resize(kSamples);
  for (int i = 0; i < kSamples; ++i)
    r.light_[static_cast<std::size_t>(i)] =
        static_cast<float>(std::pow(i / double(kSamples - 1), exponent));
  return r;
}

std::expected<ProjectorResponse, std::string> ProjectorResponse::measured(
    std::vector<float> light) {
  if (light.size() < 2)
    return std::unexpected("projector response: " + std::to_string(light.size()) +
                           " samples, expected at least 2");
  for (std::size_t i = 1; i < light.size(); ++i)
    if (!(light[i] > light[i - 1]))
      return std::unexpected("projector response: sample " + std::to_string(i) + " (" +
                             std::to_string(light[i]) + ") is not above sample " +
                             std::to_string(i - 1) + " (" + std::to_string(light[i - 1]) +
                             "); expected increasing light");
  const float top = light.back();
  const float bottom = light.front();
  for (auto& l : light) l = (l - bottom) / (top - bottom);  // black level to 0, full drive to 1
  ProjectorResponse r;
  r.light_ = std::move(light);
  return r;
}

float ProjectorResponse::light(float drive) const {
  const float x = std::clamp(drive, 0.0f, 1.0f) * static_cast<float>(light_.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(x), light_.size() - 2);
  const float t = x - static_cast<float>(i);
  return light_[i] + t * (light_[i + 1] - light_[i]);
}

float ProjectorResponse::drive(float l) const {
  l = std::clamp(l, 0.0f, 1.0f);
  const auto it = std::lower_bound(light_.begin(), light_.end(), l);
  if (it == light_.begin()) return 0.0f;
  if (it == light_.end()) return 1.0f;
  const auto i = static_cast<std::size_t>(it - light_.begin()) - 1;
  const float t = (l - light_[i]) / (light_[i + 1] - light_[i]);
  return (static_cast<float>(i) + t) / static_cast<float>(light_.size() - 1);
}

std::vector<float> ProjectorResponse::inverseTable(int n) const {
  std::vector<float> t(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    t[static_cast<std::size_t>(i)] = drive(static_cast<float>(i) / static_cast<float>(n - 1));
  return t;
}

}  // namespace procam::render
