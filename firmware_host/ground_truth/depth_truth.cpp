#include "firmware_host/ground_truth/depth_truth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/atomic_file.hpp"
#include "vision/opencv_error.hpp"
#include "vision/ply_io.hpp"

namespace procam::unit {
namespace {

DepthErrorStats summarise(const std::string& name, std::vector<float>& errors) {
  DepthErrorStats s;
  s.surface = name;
  s.pixels = errors.size();
  if (errors.empty()) return s;
  double sum = 0, sum2 = 0;
  for (float e : errors) sum += e, sum2 += double(e) * e;
  s.mean_mm = sum / static_cast<double>(errors.size());
  s.rms_mm = std::sqrt(sum2 / static_cast<double>(errors.size()));
  for (float& e : errors) e = std::abs(e);
  const std::size_t k = std::min(
      errors.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(errors.size())));
  std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(k), errors.end());
  s.p99_mm = errors[k];
  return s;
}

// 255 where a 3x3 neighbour sees another surface or a depth more than 2% different.
cv::Mat depthEdges(const cv::Mat& depth, const cv::Mat& surfaces) {
  cv::Mat edge(depth.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const std::int32_t s = surfaces.at<std::int32_t>(y, x);
      const float d = depth.at<float>(y, x);
      bool e = false;
      for (int dy = -1; dy <= 1 && !e; ++dy)
        for (int dx = -1; dx <= 1 && !e; ++dx) {
          const int u = x + dx, v = y + dy;
          if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) continue;
          const float dn = depth.at<float>(v, u);
          e = surfaces.at<std::int32_t>(v, u) != s || std::isnan(dn) != std::isnan(d) ||
              std::abs(dn - d) > 0.02f * d;
        }
      if (e) edge.at<std::uint8_t>(y, x) = 255;
    }
  return edge;
}

}  // namespace

cv::Mat depthEdgeMask(const cv::Mat& true_depth, const cv::Mat& true_surfaces) {
  return depthEdges(true_depth, true_surfaces);
}

const DepthErrorStats* DepthErrorReport::find(const std::string& surface) const {
  for (const auto& s : surfaces)
    if (s.surface == surface) return &s;
  return nullptr;
}

std::expected<DepthErrorReport, std::string> depthError(
    const std::string& camera_name, const cv::Mat& world_points,
    const vision::Pose& world_to_camera, const cv::Mat& true_depth, const cv::Mat& true_surfaces,
    const std::function<std::string(int)>& surface_name, std::size_t min_pixels) {
  const std::string what = "depth error of camera " + camera_name;
  if (world_points.type() != CV_32FC3)
    return std::unexpected(what + ": model points have type " +
                           std::to_string(world_points.type()) + ", expected CV_32FC3");
  if (true_depth.type() != CV_32FC1 || true_depth.size() != world_points.size())
    return std::unexpected(what + ": true depth is not CV_32F of the model map's size");
  if (true_surfaces.type() != CV_32SC1 || true_surfaces.size() != world_points.size())
    return std::unexpected(what + ": true surfaces are not CV_32S of the model map's size");
  DepthErrorReport r;
  r.camera = camera_name;
  r.error_mm.create(world_points.size(), CV_32FC1);
  std::map<int, std::vector<float>> by_surface;
  std::vector<float> all, edges;
  const cv::Mat edge = depthEdges(true_depth, true_surfaces);
  const auto* ed = edge.ptr<std::uint8_t>(0);
  const auto* wp = world_points.ptr<cv::Vec3f>(0);
  const auto* td = true_depth.ptr<float>(0);
  const auto* ts = true_surfaces.ptr<std::int32_t>(0);
  auto* em = r.error_mm.ptr<float>(0);
  for (std::size_t i = 0; i < world_points.total(); ++i) {
    em[i] = std::numeric_limits<float>::quiet_NaN();
    const bool seen = ts[i] != 0 && std::isfinite(td[i]);
    const bool modelled =
        std::isfinite(wp[i][0]) && std::isfinite(wp[i][1]) && std::isfinite(wp[i][2]);
    r.truth_pixels += seen && !ed[i];
    r.model_pixels += modelled;
    if (!seen || !modelled) continue;
    const double z = world_to_camera.apply(cv::Vec3d(wp[i]))[2];
    const float e = static_cast<float>(z - td[i]);
    em[i] = e;
    if (ed[i]) {
      edges.push_back(e);
      continue;
    }
    by_surface[ts[i]].push_back(e);
    all.push_back(e);
  }
  for (auto& [id, errors] : by_surface)
    if (errors.size() >= min_pixels) r.surfaces.push_back(summarise(surface_name(id), errors));
  std::sort(r.surfaces.begin(), r.surfaces.end(),
            [](const auto& a, const auto& b) { return a.surface < b.surface; });
  r.all = summarise("all", all);
  r.edges = summarise("edges", edges);
  return r;
}

std::expected<DepthErrorReport, std::string> depthErrorInSimulation(hw::sim::LightTransport& light,
                                                                    int camera,
                                                                    const cv::Mat& world_points,
                                                                    std::size_t min_pixels) {
  auto& world = light.world();
  if (camera < 0 || camera >= world.cameraCount())
    return std::unexpected("depth error: camera " + std::to_string(camera) +
                           " is not in the office");
  const auto& scene = world.scene();
  return depthError(
      world.camera(camera).name, world_points, world.camera(camera).world_to_device,
      light.trueDepth(camera), light.trueSurfaces(camera),
      [&](int id) { return scene.surfaceName(id); }, min_pixels);
}

std::expected<void, std::string> writeDepthErrorPng(const std::filesystem::path& path,
                                                    const cv::Mat& error_mm, double range_mm) {
  if (error_mm.type() != CV_32FC1 || error_mm.empty())
    return std::unexpected(path.string() + ": depth error map must be a non-empty CV_32F map");
  if (!(range_mm > 0))
    return std::unexpected(path.string() + ": range " + std::to_string(range_mm) +
                           " mm, expected a positive range");
  cv::Mat level(error_mm.size(), CV_8UC1);
  cv::Mat none(error_mm.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < error_mm.rows; ++y)
    for (int x = 0; x < error_mm.cols; ++x) {
      const float e = error_mm.at<float>(y, x);
      if (!std::isfinite(e)) {
        none.at<std::uint8_t>(y, x) = 255;
        level.at<std::uint8_t>(y, x) = 0;
        continue;
      }
      const double t = std::clamp(e / range_mm, -1.0, 1.0);
      level.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(127.5 + 127.5 * t);
    }
  cv::Mat colour;
  cv::applyColorMap(level, colour, cv::COLORMAP_JET);
  colour.setTo(cv::Scalar(0, 0, 0), none);
  std::vector<std::uint8_t> bytes;
  try {
    if (!cv::imencode(".png", colour, bytes))
      return std::unexpected(path.string() + ": PNG encoding failed");
  } catch (const cv::Exception& e) {
    return std::unexpected(path.string() + ": " + vision::openCvRefusal(e));
  }
  return vision::writeBytesAtomically(path, std::string(bytes.begin(), bytes.end()));
}

std::string depthErrorTable(const std::vector<DepthErrorReport>& reports) {
  std::string out =
      "| camera | surface | pixels | mean mm | RMS mm | p99 mm |\n|---|---|---|---|---|---|\n";
  char line[256];
  auto row = [&](const std::string& cam, const DepthErrorStats& s) {
    std::snprintf(line, sizeof line, "| %s | %s | %zu | %.2f | %.2f | %.2f |\n", cam.c_str(),
                  s.surface.c_str(), s.pixels, s.mean_mm, s.rms_mm, s.p99_mm);
    out += line;
  };
  for (const auto& r : reports) {
    for (const auto& s : r.surfaces) row(r.camera, s);
    row(r.camera, r.all);
    row(r.camera, r.edges);
  }
  return out;
}

}  // namespace procam::unit
