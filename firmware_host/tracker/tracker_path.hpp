#pragma once
// Motion for `procam track-send`: a recorded path from a text file, or a horizontal circle. Both
// give the eyes at a time since the start, so the sender can stamp and send them at any rate.
//
// Path file: one sample a line, "t_s x y z" (mono) or "t_s x y z x2 y2 z2" (left eye, right eye),
// seconds since the start and millimetres in the world frame; '#' starts a comment; times
// strictly increase. Between lines positions are interpolated linearly; after the last the path
// ends.
#include <array>
#include <expected>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace procam::unit {

struct PathPoint {
  double t_s = 0.0;
  std::array<cv::Vec3d, 2> eye_mm{};
  int count = 1;
};

struct TrackerPath {
  std::vector<PathPoint> points;
  double durationS() const { return points.empty() ? 0.0 : points.back().t_s; }
  // The eyes at t_s (clamped to the path's span).
  PathPoint at(double t_s) const;
};

std::expected<TrackerPath, std::string> parseTrackerPath(const std::string& text,
                                                         const std::string& name_for_messages);
std::expected<TrackerPath, std::string> loadTrackerPath(const std::string& file);

// A head moving round a horizontal circle at constant speed, counter-clockwise seen from above,
// starting at centre + (radius, 0, 0). Returns the head (mono) position at t_s and, through
// yaw_rad, the heading of travel (for a stereo sender).
cv::Vec3d circlePosition(const cv::Vec3d& centre_mm, double radius_mm, double period_s, double t_s,
                         double* yaw_rad = nullptr);

}  // namespace procam::unit
