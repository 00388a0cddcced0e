#include "firmware_host/sim_unit/calibration_board_poses.hpp"

#include <cmath>
#include <optional>
#include <set>

namespace procam::unit {
namespace {

constexpr double kDeg = CV_PI / 180.0;

cv::Matx33d rotX(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {1, 0, 0, 0, c, -s, 0, s, c};
}
cv::Matx33d rotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c, 0, s, 0, 1, 0, -s, 0, c};
}

cv::Vec3d unit(const cv::Vec3d& v) {
  return v / cv::norm(v);
}

// A board whose print faces `n` (towards the devices) centred at `centre`: board z = -n (OpenCV's
// detection sees the board's z pointing away from the camera), x to a viewer's right, y down.
vision::Pose facingPose(const cv::Vec3d& centre, const cv::Vec3d& n, const cv::Vec2d& tilt_deg,
                        const cv::Point3d& board_centre) {
  const cv::Vec3d z = -n;
  cv::Vec3d right = z.cross(cv::Vec3d(0, 0, 1));
  if (cv::norm(right) < 0.2) right = z.cross(cv::Vec3d(0, 1, 0));  // board nearly level
  const cv::Vec3d x = unit(right);
  const cv::Vec3d y = z.cross(x);
  const cv::Matx33d base(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
  vision::Pose p;
  p.R = base * rotX(tilt_deg[0] * kDeg) * rotY(tilt_deg[1] * kDeg);
  p.T = centre - p.R * cv::Vec3d(board_centre.x, board_centre.y, board_centre.z);
  return p;
}

struct Candidate {
  vision::Pose pose;
  std::vector<bool> seen;
  int cameras = 0;
  double gap_px = 0;  // smallest corner gap over the cameras that see it
  int cell = 0;       // which part of the projector's image the board's centre is in
};

}  // namespace

std::vector<ProjectorBoardPoses> planBoardPoses(const hw::sim::OfficeWorld& world,
                                                const SimChessboard& sim_board,
                                                const BoardPoseOptions& opt) {
  const vision::BoardSpec& board = sim_board.board;
  const auto corners = board.objectPoints();
  const auto print = board.outline(1.0 + sim_board.border_squares);
  const auto lit_area = board.outline(1.0);  // the squares must be lit; the paper edge may not be
  const cv::Point3d centre_b((board.inner.width - 1) * board.spacing_mm / 2,
                             (board.inner.height - 1) * board.spacing_mm / 2, 0);
  const cv::Vec3d room = world.installation().room.size_mm;
  const double cos_max = std::cos(opt.max_incidence_deg * kDeg);
  const int ncam = world.cameraCount();
  cv::Vec3d cam_mid(0, 0, 0);
  for (int c = 0; c < ncam; ++c) cam_mid += world.camera(c).position_mm / ncam;

  auto inRoom = [&](const cv::Vec3d& X) {
    for (int k = 0; k < 3; ++k)
      if (X[k] < 20 || X[k] > room[k] - 20) return false;
    return true;
  };

  std::vector<ProjectorBoardPoses> out(static_cast<std::size_t>(world.projectorCount()));
  for (int p = 0; p < world.projectorCount(); ++p) {
    const hw::sim::ProjectorSpec& proj = world.projector(p);
    const cv::Matx33d proj_to_world = proj.world_to_device.R.t();
    std::vector<std::vector<Candidate>> by_tilt(opt.tilts.size());
    int tried = 0;
    for (int cell = 0; cell < 9; ++cell)
      for (double d = 900; d <= 3200; d += 100) {
        const double fu = 0.35 + 0.15 * (cell % 3), fv = 0.35 + 0.15 * (cell / 3);
        const cv::Vec3d dir = unit(proj_to_world * proj.model.ray({fu * proj.model.size.width,
                                                                   fv * proj.model.size.height}));
        const cv::Vec3d X = proj.position_mm + d * dir;
        if (!inRoom(X)) continue;
        const cv::Vec3d n = unit(unit(proj.position_mm - X) + unit(cam_mid - X));
        for (std::size_t t = 0; t < opt.tilts.size(); ++t) {
          ++tried;
          Candidate cand;
          cand.cell = cell;
          cand.pose = facingPose(X, n, opt.tilts[t], centre_b);
          const cv::Vec3d normal = -(cand.pose.R * cv::Vec3d(0, 0, 1));
          auto world_of = [&](cv::Point2f q) {
            return cand.pose.apply({static_cast<double>(q.x), static_cast<double>(q.y), 0.0});
          };
          // Lit: the squares and every corner inside the projector's image, facing it,
          // not shadowed.
          const cv::Vec3d to_p = unit(proj.position_mm - X);
          bool ok = normal.dot(to_p) > cos_max;
          std::vector<cv::Vec3d> lit_pts, seen_pts;
          for (auto q : lit_area) lit_pts.push_back(world_of(q));
          for (auto q : corners) lit_pts.push_back(world_of({q.x, q.y}));
          for (auto q : print) seen_pts.push_back(world_of(q));
          for (std::size_t i = 0; ok && i < lit_pts.size(); ++i) {
            if (!inRoom(lit_pts[i])) ok = false;
            const auto px = world.projectorPixelAt(p, lit_pts[i], true);
            if (!px || px->x < 2 || px->y < 2 || px->x > proj.model.size.width - 3 ||
                px->y > proj.model.size.height - 3)
              ok = false;
          }
          for (const auto& s : seen_pts) ok = ok && inRoom(s);
          if (!ok) continue;
          seen_pts.insert(seen_pts.end(), lit_pts.begin() + 4, lit_pts.end());
          cand.seen.assign(static_cast<std::size_t>(ncam), false);
          cand.gap_px = 1e9;
          for (int c = 0; c < ncam; ++c) {
            const hw::sim::CameraSpec& cam = world.camera(c);
            if (normal.dot(unit(cam.position_mm - X)) <= cos_max) continue;
            bool seen = true;
            std::vector<cv::Point2d> img;
            for (const auto& s : seen_pts) {
              const cv::Point2d px = hw::sim::projectToDevice(cam, s);
              const double m = opt.image_margin_px;
              if (!std::isfinite(px.x) || px.x < m || px.y < m ||
                  px.x > cam.model.size.width - 1 - m || px.y > cam.model.size.height - 1 - m) {
                seen = false;
                break;
              }
              const cv::Vec3d to = cam.position_mm - s;
              const double dist = cv::norm(to);
              if (world.scene().occluded({s, to / dist}, 1.0, dist - 1.0)) {
                seen = false;
                break;
              }
              img.push_back(px);
            }
            if (!seen) continue;
            // Corner gaps: neighbours along a row (img[4..] are the inner corners).
            double gap = 1e9;
            for (int r = 0; r < board.inner.height; ++r)
              for (int k = 0; k + 1 < board.inner.width; ++k) {
                const std::size_t i = 4 + static_cast<std::size_t>(r * board.inner.width + k);
                gap = std::min(gap, cv::norm(img[i + 1] - img[i]));
              }
            if (gap < opt.min_corner_gap_px) continue;
            cand.seen[static_cast<std::size_t>(c)] = true;
            ++cand.cameras;
            cand.gap_px = std::min(cand.gap_px, gap);
          }
          if (cand.cameras > 0) by_tilt[t].push_back(std::move(cand));
        }
      }
    // One pose per tilt, in the tilts' order: the one most cameras see whole, then one in a part
    // of the projector's image no earlier pose used (the projector's principal point and lens
    // need the board in several places), then the largest in the images (finer corners, more
    // decoded pixels per view).
    ProjectorBoardPoses& plan = out[static_cast<std::size_t>(p)];
    std::set<int> used_cells;
    auto score = [&](const Candidate& c) {
      return 1000.0 * c.cameras + (used_cells.contains(c.cell) ? 0.0 : 100.0) + c.gap_px;
    };
    for (std::size_t t = 0; t < opt.tilts.size() &&
                            static_cast<int>(plan.board_to_world.size()) < opt.views_per_projector;
         ++t) {
      const Candidate* best = nullptr;
      for (const auto& c : by_tilt[t])
        if (!best || score(c) > score(*best)) best = &c;
      if (!best) continue;
      used_cells.insert(best->cell);
      plan.board_to_world.push_back(best->pose);
      plan.seen_by.push_back(best->seen);
    }
    if (plan.board_to_world.empty())
      plan.reason = "no board pose lit whole by " + proj.name + " is seen whole by a camera (" +
                    std::to_string(tried) + " poses in its beam tried)";
  }
  return out;
}

std::vector<IntrinsicsBoardPose> planIntrinsicsPoses(const hw::sim::OfficeWorld& world,
                                                     const SimChessboard& sim_board, int per_camera,
                                                     const BoardPoseOptions& opt) {
  const vision::BoardSpec& board = sim_board.board;
  const auto corners = board.objectPoints();
  const auto print = board.outline(1.0 + sim_board.border_squares);
  const auto lit_area = board.outline(1.0);
  const cv::Point3d centre_b((board.inner.width - 1) * board.spacing_mm / 2,
                             (board.inner.height - 1) * board.spacing_mm / 2, 0);
  const cv::Vec3d room = world.installation().room.size_mm;
  const double cos_max = std::cos(opt.max_incidence_deg * kDeg);
  auto inRoom = [&](const cv::Vec3d& X) {
    for (int k = 0; k < 3; ++k)
      if (X[k] < 20 || X[k] > room[k] - 20) return false;
    return true;
  };
  // Tilts away from facing the camera square-on; a square-on board is weak for Zhang's method.
  // Strong tilts: the perspective of a tilted board is what pins the focal length down.
  const std::vector<cv::Vec2d> tilts{{40, 0},   {0, 40},   {-40, 0},   {0, -40}, {30, 30},
                                     {-30, 30}, {30, -30}, {-30, -30}, {20, 0}};
  std::vector<IntrinsicsBoardPose> out;
  for (int c = 0; c < world.cameraCount(); ++c) {
    const hw::sim::CameraSpec& cam = world.camera(c);
    const cv::Matx33d cam_to_world = cam.world_to_device.R.t();
    int taken = 0;
    for (int cell = 0; cell < 9 && taken < per_camera; ++cell) {
      const double fu = 0.25 + 0.25 * (cell % 3), fv = 0.25 + 0.25 * (cell / 3);
      std::optional<IntrinsicsBoardPose> best;
      double best_gap = 0;
      // This cell's own tilt first; the others when no pose with it is lit.
      for (std::size_t ti = 0; ti < tilts.size() && !best; ++ti)
        for (double d = 500; d <= 2800; d += 100) {
          const cv::Vec2d tilt = tilts[(static_cast<std::size_t>(cell) + ti) % tilts.size()];
          const cv::Vec3d dir = unit(cam_to_world * cam.model.ray({fu * cam.model.size.width,
                                                                   fv * cam.model.size.height}));
          const cv::Vec3d X = cam.position_mm + d * dir;
          if (!inRoom(X)) continue;
          const vision::Pose pose = facingPose(X, unit(cam.position_mm - X), tilt, centre_b);
          const cv::Vec3d normal = -(pose.R * cv::Vec3d(0, 0, 1));
          auto world_of = [&](cv::Point2f q) {
            return pose.apply({static_cast<double>(q.x), static_cast<double>(q.y), 0.0});
          };
          std::vector<cv::Vec3d> lit_pts, seen_pts;
          for (auto q : lit_area) lit_pts.push_back(world_of(q));
          for (auto q : corners) lit_pts.push_back(world_of({q.x, q.y}));
          for (auto q : print) seen_pts.push_back(world_of(q));
          seen_pts.insert(seen_pts.end(), lit_pts.begin() + 4, lit_pts.end());
          bool ok = true;
          std::vector<cv::Point2d> img;
          for (const auto& pt : seen_pts) {
            const cv::Point2d px = hw::sim::projectToDevice(cam, pt);
            const double m = opt.image_margin_px;
            const cv::Vec3d to = cam.position_mm - pt;
            const double dist = cv::norm(to);
            if (!inRoom(pt) || !std::isfinite(px.x) || px.x < m || px.y < m ||
                px.x > cam.model.size.width - 1 - m || px.y > cam.model.size.height - 1 - m ||
                world.scene().occluded({pt, to / dist}, 1.0, dist - 1.0)) {
              ok = false;
              break;
            }
            img.push_back(px);
          }
          if (!ok) continue;
          double gap = 1e9;
          for (int r = 0; r < board.inner.height; ++r)
            for (int k = 0; k + 1 < board.inner.width; ++k) {
              const std::size_t i = 4 + static_cast<std::size_t>(r * board.inner.width + k);
              gap = std::min(gap, cv::norm(img[i + 1] - img[i]));
            }
          if (gap < opt.min_corner_gap_px || gap <= best_gap) continue;
          // Lit whole by one projector, facing it.
          for (int p = 0; p < world.projectorCount(); ++p) {
            const hw::sim::ProjectorSpec& proj = world.projector(p);
            if (normal.dot(unit(proj.position_mm - X)) <= cos_max) continue;
            bool lit = true;
            for (const auto& pt : lit_pts) {
              const auto px = world.projectorPixelAt(p, pt, true);
              if (!px || px->x < 2 || px->y < 2 || px->x > proj.model.size.width - 3 ||
                  px->y > proj.model.size.height - 3) {
                lit = false;
                break;
              }
            }
            if (!lit) continue;
            best = IntrinsicsBoardPose{pose, c, p};
            best_gap = gap;
            break;
          }
        }
      if (best) {
        out.push_back(*best);
        ++taken;
      }
    }
  }
  return out;
}

}  // namespace procam::unit
