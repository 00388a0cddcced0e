#include "firmware_host/ground_truth/surface_model_pair_truth.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "firmware_host/ground_truth/depth_truth.hpp"
#include "vision/triangulation_table.hpp"

namespace procam::unit {
namespace {

// Sums of one surface, turned into PairSurfaceTruth at the end.
struct Sums {
  PairSurfaceTruth t;
  double code2 = 0, gap = 0;
  std::size_t gaps = 0;
  std::vector<float> depth_errors;

  PairSurfaceTruth finish(const std::string& name) {
    t.surface = name;
    t.lit = t.decoded - t.unlit;
    if (t.lit) t.code_rms_px = std::sqrt(code2 / static_cast<double>(t.lit));
    if (gaps) t.mean_gap_mm = gap / static_cast<double>(gaps);
    t.depth_pixels = depth_errors.size();
    if (!depth_errors.empty()) {
      double e2 = 0;
      for (float& e : depth_errors) e2 += double(e) * e, e = std::abs(e);
      t.depth_rms_mm = std::sqrt(e2 / static_cast<double>(depth_errors.size()));
      const std::size_t k =
          std::min(depth_errors.size() - 1,
                   static_cast<std::size_t>(0.99 * static_cast<double>(depth_errors.size())));
      std::nth_element(depth_errors.begin(), depth_errors.begin() + static_cast<std::ptrdiff_t>(k),
                       depth_errors.end());
      t.depth_p99_mm = depth_errors[k];
    }
    return t;
  }
};

}  // namespace

std::expected<PairTruthReport, std::string> pairTruthInSimulation(
    hw::sim::LightTransport& light, const UnitCalibration& calibration, const CodeMaps& maps,
    double max_gap_mm, std::size_t min_pixels) {
  auto& world = light.world();
  const std::string what = "pair truth (camera " + std::to_string(maps.camera) + ", projector " +
                           std::to_string(maps.projector) + ")";
  if (maps.camera < 0 || maps.camera >= world.cameraCount() ||
      maps.camera >= static_cast<int>(calibration.cameras.size()) || maps.projector < 0 ||
      maps.projector >= world.projectorCount() ||
      maps.projector >= static_cast<int>(calibration.projectors.size()))
    return std::unexpected(what +
                           ": expected a camera and a projector of both the office and the "
                           "calibration");
  const cv::Mat depth = light.trueDepth(maps.camera);
  if (maps.col.type() != CV_32FC1 || maps.col.size() != depth.size() ||
      (!maps.row.empty() && (maps.row.type() != CV_32FC1 || maps.row.size() != depth.size())))
    return std::unexpected(what + ": col/row maps must be CV_32F of the camera's size " +
                           std::to_string(depth.cols) + "x" + std::to_string(depth.rows));
  auto table = vision::TriangulationTable::build(calibration.rig(maps.camera, maps.projector));
  if (!table) return std::unexpected(what + ": " + table.error());
  const bool both = !maps.row.empty();
  const auto axis = both ? vision::TriangulationAxis::kBoth : vision::TriangulationAxis::kColumns;
  cv::Mat points, gap;
  if (auto ok = table->triangulate(maps.col, maps.row, axis, points, both ? &gap : nullptr); !ok)
    return std::unexpected(what + ": " + ok.error());

  const cv::Mat surfaces = light.trueSurfaces(maps.camera);
  const cv::Mat truth = light.trueProjectorPixels(maps.camera, maps.projector);
  const cv::Mat edges = depthEdgeMask(depth, surfaces);
  std::map<int, Sums> by_surface;
  Sums all;
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x) {
      const float col = maps.col.at<float>(y, x);
      const float row = both ? maps.row.at<float>(y, x) : 0.f;
      const int sid = surfaces.at<std::int32_t>(y, x);
      if (!std::isfinite(col) || !std::isfinite(row) || sid == 0 || edges.at<std::uint8_t>(y, x))
        continue;
      for (Sums* s : {&by_surface[sid], &all}) {
        ++s->t.decoded;
        const float g = both ? gap.at<float>(y, x) : 0.f;
        const bool kept = !both || g <= max_gap_mm;
        const cv::Vec3f p = points.at<cv::Vec3f>(y, x);
        const float z = depth.at<float>(y, x);
        const bool compared = kept && std::isfinite(p[2]) && std::isfinite(z);
        const cv::Vec2f t = truth.at<cv::Vec2f>(y, x);
        if (!std::isfinite(t[0])) {
          ++s->t.unlit;
          s->t.unlit_far += compared && std::abs(p[2] - z) > kFarDepthMm;
          continue;
        }
        const double e = both ? std::hypot(col - t[0], row - t[1]) : std::abs(col - t[0]);
        s->code2 += e * e;
        const bool wrong = e > kWrongCodePx;
        s->t.wrong += wrong;
        if (both) {
          s->t.gap_cut += !kept;
          if (std::isfinite(g)) s->gap += g, ++s->gaps;
        }
        s->t.wrong_kept += wrong && kept;
        if (compared) s->depth_errors.push_back(p[2] - z);
      }
    }
  PairTruthReport r;
  r.camera = world.camera(maps.camera).name;
  r.projector = world.projector(maps.projector).name;
  for (auto& [sid, s] : by_surface)
    if (s.t.decoded >= min_pixels) r.surfaces.push_back(s.finish(world.scene().surfaceName(sid)));
  std::sort(r.surfaces.begin(), r.surfaces.end(),
            [](const auto& a, const auto& b) { return a.surface < b.surface; });
  r.all = all.finish("all");
  return r;
}

std::string pairTruthTable(const std::vector<PairTruthReport>& reports) {
  std::string out =
      "| camera | projector | surface | decoded | unlit | unlit far | code RMS px | wrong | gap "
      "cut | wrong kept | mean gap mm | depth RMS mm | depth p99 mm |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char line[320];
  auto row = [&](const PairTruthReport& r, const PairSurfaceTruth& s) {
    std::snprintf(
        line, sizeof line,
        "| %s | %s | %s | %zu | %zu | %zu | %.2f | %zu | %zu | %zu | %.2f | %.2f | %.2f |\n",
        r.camera.c_str(), r.projector.c_str(), s.surface.c_str(), s.decoded, s.unlit, s.unlit_far,
        s.code_rms_px, s.wrong, s.gap_cut, s.wrong_kept, s.mean_gap_mm, s.depth_rms_mm,
        s.depth_p99_mm);
    out += line;
  };
  for (const auto& r : reports) {
    for (const auto& s : r.surfaces) row(r, s);
    row(r, r.all);
  }
  return out;
}

}  // namespace procam::unit
