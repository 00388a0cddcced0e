#include "firmware_host/rig_calibration/unit_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <tuple>
#include <type_traits>
#include <utility>

#include "vision/calib_camera.hpp"
#include "vision/calib_corner_lines.hpp"
#include "vision/calib_projector.hpp"
#include "vision/decoder.hpp"
#include "vision/device_pose.hpp"

namespace procam::unit {
namespace {

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

// OpenCV may report a chessboard from either end (a 180-degree turn gives the same grid). The
// printed first inner cell is black (sim_calibration_board.hpp, and any board printed that
// way): when the detected first cell is the lighter of the first two, the order is reversed.
// Two cameras then agree on which physical corner is corner 0, which relating them needs.
void orientCorners(const vision::BoardSpec& board, const cv::Mat& grey,
                   std::vector<cv::Point2f>& corners) {
  const int w = board.inner.width;
  if (corners.size() != static_cast<std::size_t>(board.inner.area()) || w < 3) return;
  auto cell = [&](int i) {  // mean level at the centre of the cell right of corner i
    const cv::Point2f c = (corners[i] + corners[i + 1] + corners[i + w] + corners[i + w + 1]) / 4;
    const int x = std::clamp(static_cast<int>(std::lround(c.x)), 1, grey.cols - 2);
    const int y = std::clamp(static_cast<int>(std::lround(c.y)), 1, grey.rows - 2);
    return cv::mean(grey(cv::Rect(x - 1, y - 1, 3, 3)))[0];
  };
  if (cell(0) > cell(1)) std::reverse(corners.begin(), corners.end());
}

cv::Mat to8bit(const cv::Mat& img) {
  if (img.depth() == CV_8U) return img;
  double mx = 0;
  cv::minMaxLoc(img, nullptr, &mx);
  cv::Mat out;
  img.convertTo(out, CV_8U, mx > 0 ? 255.0 / mx : 1.0);
  return out;
}

struct View {
  int projector = 0;
  std::string name;
  std::vector<vision::BoardDetection> detection;  // per camera
  std::vector<cv::Mat> white;                     // per camera: the 8-bit white frame
  std::vector<vision::DecodedView> decoded;       // per camera
};

// A pose for the cameras' lenses alone: the white frame only.
struct LensViewData {
  std::string name;
  std::vector<vision::BoardDetection> detection;  // per camera
  std::vector<cv::Mat> white;                     // per camera
};

// A camera-projector pair calibrated together.
struct Pair {
  int camera = 0, projector = 0;
  vision::ProCamCalibration result;
  int views = 0;
};

// White, black, then each axis's bits from the most significant; only the `complement_bits`
// finest carry their complement (the coarse stripes are wide, so thresholding them against the
// white/black midpoint decides them as surely; the finest ones set the sub-stripe boundaries).
std::string codeLayout(const vision::CodeSpec& spec, int complement_bits) {
  std::string s = "white, black";
  for (auto [axis, name] : {std::pair{vision::Axis::kCols, "col"}, {vision::Axis::kRows, "row"}})
    for (int b = spec.axis(axis).bits - 1; b >= 0; --b) {
      s += std::string(", ") + name + std::to_string(b);
      if (b < complement_bits) s += std::string(", ") + name + std::to_string(b) + "~";
    }
  return s;
}

// Camera a -> camera b by minimising both cameras' corner reprojection errors over every board
// pose both used, with their lenses fixed: cv::stereoCalibrate. Averaging the per-view board
// poses (relateThroughBoard) weights each view's depth error, which is largest along the line of
// sight; the reprojection fit weights the image evidence itself.
std::optional<vision::Pose> stereoLink(const vision::BoardSpec& board,
                                       const vision::CameraCalibration& a,
                                       const vision::CameraCalibration& b, std::size_t views,
                                       const vision::Pose& guess) {
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> ia, ib;
  for (std::size_t g = 0; g < views; ++g)
    if (a.views[g].used && b.views[g].used) {
      obj.push_back(board.objectPoints());
      ia.push_back(a.views[g].corners);
      ib.push_back(b.views[g].corners);
    }
  if (obj.size() < 2) return std::nullopt;
  cv::Mat Ka(a.model.K), Kb(b.model.K), Da = a.model.distortionMat(), Db = b.model.distortionMat();
  cv::Mat R(guess.R), T(guess.T), E, F;
  try {
    cv::stereoCalibrate(obj, ia, ib, Ka, Da, Kb, Db, a.model.size, R, T, E, F,
                        cv::CALIB_FIX_INTRINSIC | cv::CALIB_USE_EXTRINSIC_GUESS,
                        {cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12});
  } catch (const cv::Exception&) {
    return std::nullopt;  // the board-frame average stands
  }
  vision::Pose p;
  p.R = cv::Matx33d(R.ptr<double>());
  p.T = cv::Vec3d(T.ptr<double>());
  if (!p.validate("stereo link")) return std::nullopt;
  return p;
}

// Step 4: every view's corners and codes in one bundle adjustment, started from steps 1-3.
// A failure leaves the pairwise result (and says why).
template <class Say>
void refineWhole(const vision::BoardSpec& board, const std::vector<View>& views,
                 const std::vector<LensViewData>& lens_views,
                 const std::vector<std::optional<vision::CameraCalibration>>& cams,
                 const std::vector<std::optional<vision::Pose>>& world_to_cam,
                 const UnitCalibrationOptions& opt, Say& say, UnitCalibrationResult& out) {
  const std::size_t ncam = cams.size();
  vision::BundleProblem pb;
  pb.board = board;
  for (std::size_t c = 0; c < ncam; ++c) {
    const auto& d = out.calibration.cameras[c];
    pb.cameras.push_back({d.name, d.model, d.world_to_device, d.calibrated, c == 0});
  }
  for (const auto& d : out.calibration.projectors)
    pb.projectors.push_back({d.name, d.model, d.world_to_device, d.calibrated, false});
  const std::size_t all = views.size() + lens_views.size();
  for (std::size_t g = 0; g < all; ++g) {
    vision::BundleView bv;
    const bool coded = g < views.size();
    bv.name = coded ? views[g].name : lens_views[g - views.size()].name;
    bv.projector = coded ? views[g].projector : -1;
    bool placed = false;
    for (std::size_t c = 0; c < ncam; ++c) {
      const bool used = cams[c] && world_to_cam[c] && cams[c]->views[g].used;
      bv.corners.push_back(used ? cams[c]->views[g].corners : std::vector<cv::Point2f>{});
      bv.codes.push_back(coded ? views[g].decoded[c] : vision::DecodedView{});
      if (used && !placed) {  // the start: the first camera's own estimate of the board
        bv.board_to_world = cams[c]->views[g].board_to_device.then(world_to_cam[c]->inverse());
        placed = true;
      }
    }
    if (placed) pb.views.push_back(std::move(bv));
  }
  auto r = vision::refineUnitBundle(pb, opt.refinement);
  out.refinement_problem = std::move(pb);
  if (!r) {
    out.refinement_error = r.error();
    say("joint refinement failed, the pairwise calibration stands: " + r.error());
    return;
  }
  say("joint refinement: " + std::to_string(out.refinement_problem.views.size()) +
      " board poses, " + std::to_string(r->corners) + " corners, " + std::to_string(r->codes) +
      " code samples (" + std::to_string(r->outliers) + " outliers), " +
      std::to_string(r->iterations) + " iterations: RMS corners " +
      fmt("%.3f px", r->corner_rms_px) + fmt(", codes %.3f projector px", r->code_rms_px));
  applyRefinement(std::move(*r), out);
}

}  // namespace

void applyRefinement(vision::BundleResult r, UnitCalibrationResult& out) {
  out.calibration = out.unrefined;
  out.refined = true;
  // Cameras and projectors alike: a device the refinement had data for (corners for a camera,
  // code samples for a projector) takes its refined lens and pose.
  auto take = [](auto& devices, auto& results, const auto& refined, const auto& reports,
                 std::size_t vision::BundleDeviceReport::*samples) {
    for (std::size_t i = 0; i < devices.size() && i < refined.size(); ++i) {
      auto& d = devices[i];
      if (!d.calibrated || reports[i].*samples == 0) continue;
      d.model = refined[i].model;
      d.world_to_device = refined[i].world_to_device;
      d.rms_px = reports[i].rms_px;
      if (!results[i].detail.ends_with("; refined jointly"))
        results[i].detail += "; refined jointly";
    }
  };
  take(out.calibration.cameras, out.cameras, r.cameras, r.camera_reports,
       &vision::BundleDeviceReport::corners);
  take(out.calibration.projectors, out.projectors, r.projectors, r.projector_reports,
       &vision::BundleDeviceReport::codes);
  out.refinement = std::move(r);
}

std::expected<UnitCalibrationResult, std::string> calibrateUnit(PlaneCapture& capture,
                                                                const hw::UnitDescription& unit,
                                                                const BoardSession& session,
                                                                const UnitCalibrationOptions& opt) {
  const int ncam = static_cast<int>(unit.cameras.size());
  const int nproj = static_cast<int>(unit.projectors.size());
  auto say = [&](const std::string& line) {
    if (opt.progress) opt.progress(line);
  };
  if (capture.cameraCount() != ncam)
    return std::unexpected("calibrate: unit '" + unit.name + "' has " + std::to_string(ncam) +
                           " cameras but the capture gives " +
                           std::to_string(capture.cameraCount()));
  if (static_cast<int>(session.views.size()) != nproj || !session.place)
    return std::unexpected("calibrate: the board session must plan views for each of the " +
                           std::to_string(nproj) + " projectors and be able to place the board");
  if (ncam < 1) return std::unexpected("calibrate: unit '" + unit.name + "' has no camera");

  UnitCalibrationResult out;
  out.cameras.resize(static_cast<std::size_t>(ncam));
  out.projectors.resize(static_cast<std::size_t>(nproj));
  out.calibration.cameras.resize(static_cast<std::size_t>(ncam));
  out.calibration.projectors.resize(static_cast<std::size_t>(nproj));
  for (int c = 0; c < ncam; ++c) {
    out.cameras[c].name = out.calibration.cameras[c].name = unit.cameras[c].name;
    out.calibration.cameras[c].model.size = {unit.cameras[c].width, unit.cameras[c].height};
  }
  for (int p = 0; p < nproj; ++p) {
    out.projectors[p].name = out.calibration.projectors[p].name = unit.projectors[p].name;
    out.calibration.projectors[p].model.size = {unit.projectors[p].width,
                                                unit.projectors[p].height};
  }

  vision::DecodeOptions dopt;
  dopt.shadow_threshold = opt.shadow_threshold;
  dopt.subpixel = opt.subpixel;

  // ---- Capture: every planned pose of every projector.
  int poses_total = static_cast<int>(session.intrinsics_views.size()), poses = 0;
  for (int p = 0; p < nproj; ++p) poses_total += std::max(session.views[p], 0);
  auto posed = [&] {
    if (opt.poses_done) opt.poses_done(++poses, poses_total);
  };
  auto stopped = [&] { return opt.stop && opt.stop(); };
  auto stopMessage = [&] {
    return "stopped after " + std::to_string(poses) + " of " + std::to_string(poses_total) +
           " board poses, nothing calibrated";
  };
  std::vector<View> views;
  for (int p = 0; p < nproj; ++p) {
    const auto& pd = unit.projectors[p];
    if (session.views[p] <= 0) {
      out.projectors[p].detail =
          session.no_views.size() > static_cast<std::size_t>(p) && !session.no_views[p].empty()
              ? session.no_views[p]
              : "no board pose planned";
      say(pd.name + ": " + out.projectors[p].detail);
      continue;
    }
    auto spec = vision::CodeSpec::make(
        {.proj_width = pd.width, .proj_height = pd.height, .step = opt.step});
    if (!spec) return std::unexpected("calibrate: projector '" + pd.name + "': " + spec.error());
    auto frames = vision::parseLayout(codeLayout(*spec, opt.complement_bits), *spec);
    if (!frames) return std::unexpected("calibrate: " + frames.error());
    const std::vector<cv::Mat> planes = vision::renderSequence(*spec, *frames);
    for (int v = 0; v < session.views[p]; ++v) {
      if (stopped()) return std::unexpected(stopMessage());
      View view;
      view.projector = p;
      view.name = pd.name + "#" + std::to_string(v + 1);
      if (auto placed = session.place(p, v); !placed)
        return std::unexpected("calibrate: placing the board for " + view.name + ": " +
                               placed.error());
      auto shots = capture.capturePlanes(p, planes);
      if (!shots && stopped())
        return std::unexpected(stopMessage() + " (" + view.name + ": " + shots.error() + ")");
      if (!shots) return std::unexpected("calibrate: " + view.name + ": " + shots.error());
      out.captures += static_cast<int>(planes.size());
      std::string line =
          view.name + " (" + std::to_string(v + 1) + "/" + std::to_string(session.views[p]) + "):";
      for (int c = 0; c < ncam; ++c) {
        std::vector<cv::Mat> per_plane;
        for (auto& s : *shots) per_plane.push_back(s[static_cast<std::size_t>(c)]);
        const cv::Mat grey = to8bit(per_plane[0]);  // the white frame lights the board
        auto det = vision::detectBoard(session.board, grey, view.name);
        orientCorners(session.board, grey, det.corners);
        auto maps = vision::decode(*spec, *frames, per_plane, dopt);
        if (!maps)
          return std::unexpected("calibrate: decoding " + view.name + " in " +
                                 unit.cameras[c].name + ": " + maps.error());
        line += " " + unit.cameras[c].name + " " +
                (det.found() ? std::to_string(det.corners.size()) + " corners"
                             : "no board (" + det.failure + ")") +
                ", " + fmt("%.1f%% decoded", 100.0 * maps->validFraction()) + ";";
        view.detection.push_back(std::move(det));
        view.white.push_back(grey);
        view.decoded.push_back({view.name, maps->col, maps->row});
      }
      line.pop_back();
      say(line);
      posed();
      views.push_back(std::move(view));
    }
  }

  // ---- Poses for the cameras' lenses: the white frame only.
  std::vector<LensViewData> lens_views;
  for (std::size_t i = 0; i < session.intrinsics_views.size(); ++i) {
    const int p = session.intrinsics_views[i];
    if (p < 0 || p >= nproj || !session.place_intrinsics)
      return std::unexpected("calibrate: lens view " + std::to_string(i + 1) +
                             ": expected a projector index below " + std::to_string(nproj) +
                             " and a way to place the board");
    if (stopped()) return std::unexpected(stopMessage());
    LensViewData view;
    view.name = "lens#" + std::to_string(i + 1);
    if (auto placed = session.place_intrinsics(static_cast<int>(i)); !placed)
      return std::unexpected("calibrate: placing the board for " + view.name + ": " +
                             placed.error());
    const cv::Mat white(unit.projectors[p].height, unit.projectors[p].width, CV_8UC1,
                        cv::Scalar(255));
    auto shots = capture.capturePlanes(p, std::span<const cv::Mat>(&white, 1));
    if (!shots && stopped())
      return std::unexpected(stopMessage() + " (" + view.name + ": " + shots.error() + ")");
    if (!shots) return std::unexpected("calibrate: " + view.name + ": " + shots.error());
    ++out.captures;
    std::string line = view.name + " (" + std::to_string(i + 1) + "/" +
                       std::to_string(session.intrinsics_views.size()) + ", lit by " +
                       unit.projectors[p].name + "):";
    for (int c = 0; c < ncam; ++c) {
      const cv::Mat grey = to8bit((*shots)[0][static_cast<std::size_t>(c)]);
      auto det = vision::detectBoard(session.board, grey, view.name);
      orientCorners(session.board, grey, det.corners);
      line += " " + unit.cameras[c].name +
              (det.found() ? " " + std::to_string(det.corners.size()) + " corners;" : " no board;");
      view.detection.push_back(std::move(det));
      view.white.push_back(grey);
    }
    line.pop_back();
    say(line);
    posed();
    lens_views.push_back(std::move(view));
  }

  // ---- 1. Camera intrinsics from every pose each camera saw (the coded views first, so a
  // view's index is the same in `views` and in the camera's calibration).
  const std::size_t all_views = views.size() + lens_views.size();
  std::vector<std::optional<vision::CameraCalibration>> cams(static_cast<std::size_t>(ncam));
  for (int c = 0; c < ncam; ++c) {
    std::vector<vision::BoardDetection> found;
    std::vector<const cv::Mat*> whites;
    for (const auto& v : views) {
      found.push_back(v.detection[c]);
      whites.push_back(&v.white[c]);
    }
    for (const auto& v : lens_views) {
      found.push_back(v.detection[c]);
      whites.push_back(&v.white[c]);
    }
    const cv::Size size{unit.cameras[c].width, unit.cameras[c].height};
    vision::CameraCalibrationOptions copt;
    copt.flags = opt.camera_flags;
    auto cal = vision::calibrateCamera(session.board, found, size, copt);
    // The detector's corners, then corners from whole grid lines under the lens just fitted,
    // and the lens again (unit_calibration_corners.hpp): each round straightens the lines
    // with a better distortion estimate.
    for (int round = 0; cal && round < opt.corner_refinement_rounds; ++round) {
      std::vector<vision::BoardDetection> refined = found;
      for (std::size_t g = 0; g < refined.size(); ++g)
        if (refined[g].found())
          refined[g].corners = vision::refineCornersAlongLines(session.board, *whites[g],
                                                               cal->model, found[g].corners);
      auto again = vision::calibrateCamera(session.board, refined, size, copt);
      if (!again) break;
      cal = std::move(again);
    }
    auto& rep = out.cameras[c];
    if (!cal) {
      rep.detail = "camera calibration failed: " + cal.error();
      say(rep.name + ": " + rep.detail);
      continue;
    }
    rep.views = static_cast<int>(cal->usedViews().size());
    out.calibration.cameras[c].model = cal->model;
    out.calibration.cameras[c].rms_px = cal->rms_px;
    say(rep.name + ": intrinsics from " + std::to_string(rep.views) + " views, " +
        fmt("RMS %.3f px", cal->rms_px) + fmt(", f %.1f", cal->model.fx()) +
        fmt(" %.1f", cal->model.fy()) + fmt(", c %.1f", cal->model.cx()) +
        fmt(" %.1f", cal->model.cy()));
    cams[c] = std::move(*cal);
  }

  // ---- 2. Every camera-projector pair with enough views.
  std::vector<Pair> pairs;
  std::vector<std::string> pair_notes(static_cast<std::size_t>(nproj));
  vision::ProjectorCalibrationOptions popt;
  popt.sample_stride = opt.sample_stride;
  for (int p = 0; p < nproj; ++p)
    for (int c = 0; c < ncam; ++c) {
      if (!cams[c]) continue;
      vision::CameraCalibration sub;
      sub.model = cams[c]->model;
      sub.rms_px = cams[c]->rms_px;
      std::vector<vision::DecodedView> decoded;
      int used = 0;
      for (std::size_t g = 0; g < views.size(); ++g) {
        if (views[g].projector != p) continue;
        sub.views.push_back(cams[c]->views[g]);
        decoded.push_back(views[g].decoded[c]);
        used += cams[c]->views[g].used ? 1 : 0;
      }
      const std::string pair_name = unit.cameras[c].name + "+" + unit.projectors[p].name;
      if (sub.views.empty()) continue;
      if (used < opt.min_pair_views) {
        pair_notes[p] += pair_name + ": board found in " + std::to_string(used) + " of " +
                         std::to_string(sub.views.size()) + " views, " +
                         std::to_string(opt.min_pair_views) + " needed; ";
        continue;
      }
      auto pc = vision::calibrateProCam(
          session.board, sub, decoded, {unit.projectors[p].width, unit.projectors[p].height}, popt);
      if (!pc) {
        pair_notes[p] += pair_name + ": " + pc.error() + "; ";
        say(pair_name + ": " + pc.error());
        continue;
      }
      say(pair_name + ": " + std::to_string(used) + " views, joint RMS camera " +
          fmt("%.3f px", pc->joint_camera_rms_px) +
          fmt(", projector %.3f px", pc->joint_projector_rms_px) +
          fmt(", f %.1f", pc->rig.projector.fx()) + fmt(" %.1f", pc->rig.projector.fy()) +
          fmt(", c %.1f", pc->rig.projector.cx()) + fmt(" %.1f", pc->rig.projector.cy()));
      pairs.push_back({c, p, std::move(*pc), used});
    }
  auto pairOf = [&](int c, int p) -> const Pair* {
    for (const auto& pr : pairs)
      if (pr.camera == c && pr.projector == p) return &pr;
    return nullptr;
  };

  // ---- 3. One world frame, anchored at camera 0's surveyed pose.
  std::vector<std::optional<vision::Pose>> world_to_cam(static_cast<std::size_t>(ncam));
  if (cams[0]) {
    world_to_cam[0] = opt.camera0_world_to_device;
    out.cameras[0].detail = "surveyed mounting pose; intrinsics from the board";
  }
  for (int c = 1; c < ncam; ++c) {
    if (!cams[c] || !cams[0]) {
      if (cams[c]) out.cameras[c].detail = "camera 0 is not calibrated: no world frame";
      continue;
    }
    std::vector<vision::Pose> a, b;
    for (std::size_t g = 0; g < all_views; ++g)
      if (cams[0]->views[g].used && cams[c]->views[g].used) {
        a.push_back(cams[0]->views[g].board_to_device);
        b.push_back(cams[c]->views[g].board_to_device);
      }
    if (!a.empty()) {
      auto rel = vision::relateThroughBoard(session.board, a, b);
      if (rel && a.size() >= 2) {
        // The least-squares fit of the corners' reprojections in both cameras (OpenCV's
        // stereoCalibrate with both lenses held), started from the board-frame average.
        if (auto st = stereoLink(session.board, *cams[0], *cams[c], all_views, *rel)) rel = *st;
      }
      if (rel) {
        world_to_cam[c] = world_to_cam[0]->then(*rel);
        out.cameras[c].detail = "through " + std::to_string(a.size()) +
                                " board poses shared with " + unit.cameras[0].name;
        continue;
      }
    }
    for (int p = 0; p < nproj && !world_to_cam[c]; ++p) {
      const Pair* p0 = pairOf(0, p);
      const Pair* pc = pairOf(c, p);
      if (!p0 || !pc) continue;
      const vision::Pose cam0_to_c =
          p0->result.rig.cam_to_proj.then(pc->result.rig.cam_to_proj.inverse());
      world_to_cam[c] = world_to_cam[0]->then(cam0_to_c);
      out.cameras[c].detail = "through projector " + unit.projectors[p].name;
    }
    if (!world_to_cam[c])
      out.cameras[c].detail = "shares no board pose and no projector with " + unit.cameras[0].name;
  }
  for (int c = 0; c < ncam; ++c) {
    if (!world_to_cam[c]) continue;
    out.calibration.cameras[c].world_to_device = *world_to_cam[c];
    out.calibration.cameras[c].calibrated = true;
    out.cameras[c].calibrated = true;
    say(unit.cameras[c].name + ": " + out.cameras[c].detail);
  }

  for (int p = 0; p < nproj; ++p) {
    const Pair* best = nullptr;
    for (const auto& pr : pairs) {
      if (pr.projector != p || !world_to_cam[pr.camera]) continue;
      // The pair with the most board views (a view more moved wall_east's principal point by
      // 8 px, more than the link between the cameras costs: 2-3 mm, 0.06 deg), then camera
      // 0's pair (no second link), then the best-fitting one.
      auto key = [](const Pair& q) {
        return std::tuple(-q.views, q.camera != 0, q.result.joint_projector_rms_px);
      };
      if (!best || key(pr) < key(*best)) best = &pr;
    }
    auto& rep = out.projectors[p];
    auto& dev = out.calibration.projectors[p];
    if (!best) {
      if (rep.detail.empty())
        rep.detail = pair_notes[p].empty() ? "no camera-projector pair calibrated"
                                           : pair_notes[p].substr(0, pair_notes[p].size() - 2);
      say(rep.name + ": not calibrated: " + rep.detail);
      continue;
    }
    dev.model = best->result.rig.projector;
    dev.rms_px = best->result.joint_projector_rms_px;
    dev.world_to_device = world_to_cam[best->camera]->then(best->result.rig.cam_to_proj);
    dev.calibrated = true;
    rep.calibrated = true;
    rep.views = best->views;
    rep.detail =
        "with " + unit.cameras[best->camera].name + " (" + std::to_string(best->views) + " views)";
    say(rep.name + ": calibrated " + rep.detail);
  }
  out.unrefined = out.calibration;
  if (opt.joint_refinement)
    refineWhole(session.board, views, lens_views, cams, world_to_cam, opt, say, out);
  return out;
}

}  // namespace procam::unit
