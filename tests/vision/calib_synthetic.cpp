#include "tests/vision/calib_synthetic.hpp"

#include <cmath>
#include <limits>

#include <opencv2/calib3d.hpp>

namespace procam::vision::test {

namespace {

Pose poseFromEuler(double rx_deg, double ry_deg, double rz_deg, cv::Vec3d t) {
  const double k = CV_PI / 180;
  cv::Matx33d Rx, Ry, Rz;
  cv::Rodrigues(cv::Vec3d(rx_deg * k, 0, 0), Rx);
  cv::Rodrigues(cv::Vec3d(0, ry_deg * k, 0), Ry);
  cv::Rodrigues(cv::Vec3d(0, 0, rz_deg * k), Rz);
  Pose p;
  p.R = Rz * Ry * Rx;
  p.T = t;
  return p;
}

}  // namespace

ProCamRig syntheticRig() {
  ProCamRig rig;
  rig.camera.K = cv::Matx33d(1400, 0, 652, 0, 1402, 505, 0, 0, 1);
  rig.camera.dist = {-0.12, 0.09, 0.0006, -0.0004, 0, 0, 0, 0};
  rig.camera.dist_count = 5;
  rig.camera.size = {1280, 1024};
  // A projector with its lens offset (principal point below the image centre), beside the camera.
  rig.projector.K = cv::Matx33d(1650, 0, 630, 0, 1655, 600, 0, 0, 1);
  rig.projector.dist = {0.04, -0.05, 0.0003, 0.0002, 0, 0, 0, 0};
  rig.projector.dist_count = 5;
  rig.projector.size = {1280, 800};
  rig.cam_to_proj = poseFromEuler(0.5, 12, 1, {-260, -150, 20});
  return rig;
}

BoardSpec syntheticBoard() {
  BoardSpec b;
  b.kind = BoardKind::kChess;
  b.inner = {9, 7};
  b.spacing_mm = 60;
  return b;
}

std::vector<Pose> syntheticBoardPoses() {
  // The board's centre is near the optical axis; the origin is the first inner corner.
  const cv::Vec3d centre(-240, -180, 0);
  std::vector<Pose> out;
  const double tilts[][4] = {{20, 0, 0, 1100},  {-22, 5, 10, 1200}, {0, 25, -5, 1000},
                             {5, -25, 3, 1300}, {15, 15, 20, 1400}, {-15, -18, -15, 950},
                             {10, -8, 40, 1150}};
  for (const auto& t : tilts) {
    Pose p = poseFromEuler(t[0], t[1], t[2], {0, 0, 0});
    p.T = cv::Vec3d(0, 0, t[3]) + p.R * centre;
    out.push_back(p);
  }
  return out;
}

namespace {

// Board point hit by the camera ray through a (sub)pixel; NaN when the ray misses the plane.
cv::Vec2d boardHit(const CameraModel& cam, const Pose& b2c, cv::Point2d px) {
  const cv::Vec3d r = cam.ray(px);
  const cv::Vec3d n(b2c.R(0, 2), b2c.R(1, 2), b2c.R(2, 2));
  const double t = n.dot(b2c.T) / n.dot(r);
  if (!(t > 0)) return {std::nan(""), std::nan("")};
  const cv::Vec3d b = b2c.R.t() * (t * r - b2c.T);
  return {b[0], b[1]};
}

}  // namespace

cv::Mat renderBoard(const CameraModel& cam, const BoardSpec& board, const Pose& b2c, double noise,
                    std::uint64_t seed) {
  const double s = board.spacing_mm;
  const auto outline = board.outline(1.6);  // the paper: white beyond the outer squares
  const double x0 = outline[0].x, y0 = outline[0].y, x1 = outline[2].x, y1 = outline[2].y;
  // Rays at the pixel corners, exactly; the 3x3 sub-samples inside a pixel interpolate them (the
  // lens is smooth over a pixel), which keeps rendering fast.
  const int W = cam.size.width, H = cam.size.height;
  cv::Mat rays(H + 1, W + 1, CV_64FC3);
  cv::parallel_for_(cv::Range(0, H + 1), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y)
      for (int x = 0; x <= W; ++x) rays.at<cv::Vec3d>(y, x) = cam.ray({x - 0.5, y - 0.5});
  });
  const cv::Vec3d n(b2c.R(0, 2), b2c.R(1, 2), b2c.R(2, 2));
  const double nd = n.dot(b2c.T);
  const cv::Matx33d Rt = b2c.R.t();
  cv::Mat img(cam.size, CV_32F);
  cv::parallel_for_(cv::Range(0, H), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y)
      for (int x = 0; x < W; ++x) {
        const cv::Vec3d r00 = rays.at<cv::Vec3d>(y, x), r01 = rays.at<cv::Vec3d>(y, x + 1);
        const cv::Vec3d r10 = rays.at<cv::Vec3d>(y + 1, x), r11 = rays.at<cv::Vec3d>(y + 1, x + 1);
        double sum = 0;
        for (int sy = 0; sy < 3; ++sy)
          for (int sx = 0; sx < 3; ++sx) {
            const double fx = (sx + 0.5) / 3, fy = (sy + 0.5) / 3;
            const cv::Vec3d r =
                (1 - fy) * ((1 - fx) * r00 + fx * r01) + fy * ((1 - fx) * r10 + fx * r11);
            const double t = nd / n.dot(r);
            double v = 120;  // wall
            if (t > 0) {
              const cv::Vec3d b = Rt * (t * r - b2c.T);
              if (b[0] >= x0 && b[0] <= x1 && b[1] >= y0 && b[1] <= y1) {
                // The inner corners sit at multiples of s; the square up-left of (0, 0) is black.
                const int i = static_cast<int>(std::floor(b[0] / s)) + 1;
                const int j = static_cast<int>(std::floor(b[1] / s)) + 1;
                const bool inside = b[0] >= -s && b[0] < board.inner.width * s && b[1] >= -s &&
                                    b[1] < board.inner.height * s;
                v = (inside && (i + j) % 2 == 0) ? 25 : 230;
              }
            }
            sum += v;
          }
        img.at<float>(y, x) = static_cast<float>(sum / 9);
      }
  });
  cv::Mat noise_img(cam.size, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise_img, cv::RNG::NORMAL, 0, noise);
  img += noise_img;
  cv::Mat out;
  img.convertTo(out, CV_8U);
  return out;
}

DecodedView decodeBoard(const ProCamRig& rig, const BoardSpec& board, const Pose& b2c,
                        double noise_px, int step, std::uint64_t seed) {
  DecodedView v;
  v.col = cv::Mat(rig.camera.size, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  v.row = v.col.clone();
  const auto outline = board.outline(1.0);
  const Pose b2p = b2c.then(rig.cam_to_proj);
  cv::RNG rng(seed);
  for (int y = 0; y < rig.camera.size.height; ++y)
    for (int x = 0; x < rig.camera.size.width; ++x) {
      const cv::Vec2d b = boardHit(rig.camera, b2c, {double(x), double(y)});
      if (!(b[0] >= outline[0].x && b[0] <= outline[2].x && b[1] >= outline[0].y &&
            b[1] <= outline[2].y))
        continue;
      cv::Point2d p = rig.projector.project(b2p.apply({b[0], b[1], 0}));
      if (!(p.x >= 0 && p.y >= 0 && p.x <= rig.projector.size.width - 1 &&
            p.y <= rig.projector.size.height - 1))
        continue;
      if (step > 0) {
        // The centre of the stripe holding the pixel that lit this point.
        p.x = std::floor((p.x + 0.5) / step) * step + (step - 1) * 0.5;
        p.y = std::floor((p.y + 0.5) / step) * step + (step - 1) * 0.5;
      } else {
        p.x += rng.gaussian(noise_px);
        p.y += rng.gaussian(noise_px);
      }
      v.col.at<float>(y, x) = static_cast<float>(p.x);
      v.row.at<float>(y, x) = static_cast<float>(p.y);
    }
  return v;
}

}  // namespace procam::vision::test
