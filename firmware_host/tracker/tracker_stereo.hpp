#pragma once
// Two eyes from a head pose. The head is the point midway between the eyes; yaw is the heading
// of the gaze about the world's +z (up) axis, measured from +x towards +y (counter-clockwise seen
// from above), in radians. Looking along f = (cos yaw, sin yaw, 0) with z up, the viewer's right
// is r = f x z = (sin yaw, -cos yaw, 0): the right eye sits at head + ipd/2 r, the left at
// head - ipd/2 r. Pitch and roll are not carried: for a viewer walking in an office the eyes stay
// level to within a few millimetres, well inside the 1998 system's registration error.
#include <array>

#include <opencv2/core.hpp>

namespace procam::unit {

// Adult interpupillary distances lie between about 50 and 75 mm (Dodgson, "Variation and
// extrema of human interpupillary distance", SPIE 5291, 2004: mean 63 mm); these bounds are wider
// so that a child or a measurement error is not refused, but a value in metres or cm is.
inline constexpr double kMinIpdMm = 40.0;
inline constexpr double kMaxIpdMm = 90.0;
inline constexpr double kDefaultIpdMm = 63.0;

// {left, right} eye positions, millimetres, same frame as head_mm.
std::array<cv::Vec3d, 2> eyesFromHead(const cv::Vec3d& head_mm, double ipd_mm, double yaw_rad);

}  // namespace procam::unit
