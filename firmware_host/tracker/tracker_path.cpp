#include "firmware_host/tracker/tracker_path.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "vision/input_file.hpp"
#include "vision/input_limits.hpp"

namespace procam::unit {

PathPoint TrackerPath::at(double t_s) const {
  if (points.empty()) return {};
  if (t_s <= points.front().t_s) return points.front();
  if (t_s >= points.back().t_s) return points.back();
  const auto hi = std::upper_bound(points.begin(), points.end(), t_s,
                                   [](double t, const PathPoint& p) { return t < p.t_s; });
  const PathPoint& b = *hi;
  const PathPoint& a = *(hi - 1);
  const double w = (t_s - a.t_s) / (b.t_s - a.t_s);
  PathPoint out = a;
  out.t_s = t_s;
  if (a.count == b.count)
    for (std::size_t e = 0; e < 2; ++e) out.eye_mm[e] = a.eye_mm[e] * (1.0 - w) + b.eye_mm[e] * w;
  return out;
}

std::expected<TrackerPath, std::string> parseTrackerPath(const std::string& text,
                                                         const std::string& name) {
  TrackerPath path;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string raw = line;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::vector<double> v;
    std::string w;
    bool bad = false;
    while (words >> w) {
      char* end = nullptr;
      const double x = std::strtod(w.c_str(), &end);
      if (end == w.c_str() || *end != '\0' || !std::isfinite(x)) bad = true;
      v.push_back(x);
    }
    if (v.empty() && !bad) continue;
    const std::string where = name + ":" + std::to_string(line_no) + ": ";
    if (bad || (v.size() != 4 && v.size() != 7))
      return std::unexpected(where + "line '" + raw +
                             "': expected 't_s x y z' or 't_s x y z x2 y2 z2' (seconds, mm)");
    PathPoint p;
    p.t_s = v[0];
    p.count = v.size() == 7 ? 2 : 1;
    p.eye_mm[0] = cv::Vec3d(v[1], v[2], v[3]);
    p.eye_mm[1] = p.count == 2 ? cv::Vec3d(v[4], v[5], v[6]) : p.eye_mm[0];
    if (p.t_s < 0 || (!path.points.empty() && p.t_s <= path.points.back().t_s))
      return std::unexpected(where + "time " + std::to_string(p.t_s) +
                             " s: expected >= 0 and after the line before");
    path.points.push_back(p);
  }
  if (path.points.empty()) return std::unexpected(name + ": no samples: expected one a line");
  return path;
}

std::expected<TrackerPath, std::string> loadTrackerPath(const std::string& file) {
  auto text = vision::readInputFile(
      file, vision::InputKind::kSmallText,
      "a tracker path file (text of at most " + vision::byteSize(vision::kMaxSmallTextBytes) + ")");
  if (!text) return std::unexpected(text.error());
  return parseTrackerPath(*text, file);
}

cv::Vec3d circlePosition(const cv::Vec3d& centre_mm, double radius_mm, double period_s, double t_s,
                         double* yaw_rad) {
  const double phase = 2.0 * std::numbers::pi * t_s / period_s;
  if (yaw_rad) *yaw_rad = phase + std::numbers::pi / 2;  // counter-clockwise: tangent leads by 90°
  return centre_mm + cv::Vec3d(radius_mm * std::cos(phase), radius_mm * std::sin(phase), 0.0);
}

}  // namespace procam::unit
