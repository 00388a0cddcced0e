// Why the shipped calibration of the shared sample bends its plates (issue 4, label data):
// each convention the original tool could have used differently from procam's reading, tried on
// the plates with an exact ray-ray written here (docs/calibration.md has the table).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>

#include "tests/support/test_paths.hpp"
#include "tests/vision/calib_sample.hpp"
#include "vision/calib_io.hpp"

namespace procam::vision {
namespace {

using test::planeRms;
using test::Sample;

// Issue 4: the shipped calibration's plates bend (sub-pixel: 0.74-2.08 mm about a plane, 0.55-0.76
// mm about a quadric). Each convention the original tool (kamino410/procam-calibration,
// calibrate.py) could have used differently from procam's reading is tried on the plates, with an
// exact ray-ray written here so that nothing of the table or the reader is assumed:
//  - the tool calibrates the projector with cv2.calibrateCamera on its corner estimates, so its
//    distortion maps undistorted to distorted like a camera's (procam undistorts projector pixels
//    with the inverse, as cv::undistortPoints does); the other way round is tried;
//  - its projector coordinate is gc_step * getProjPixel(), the stripe's first pixel (procam: the
//    stripe centre 2c + 0.5, hence -0.5); offsets 0 and -1 are tried, and step 1 (the patterns'
//    own 1024x768 grid);
//  - R/T from cv2.stereoCalibrate(camera first, projector second): X_proj = R X_cam + T; the
//    inverse is tried;
//  - the 5 coefficients as OpenCV orders them (k1 k2 p1 p2 k3); (k1 k2 k3 p1 p2) and p1/p2
//    swapped are tried;
//  - img_shape is numpy's (height, width), and the tool passed (h, w) to calibrateCamera as the
//    image size, which only seeds the principal point; the model with the axes swapped is tried;
//  - the tool's earlier result for the same captures (sample_data/calibration_result.xml at
//    commit ccf1cd8, made with step 1 on the 1024x768 grid, rms 0.425) is tried as a second
//    calibration, its numbers quoted below.
struct Hypothesis {
  std::string name;
  ProCamRig rig;
  double scale = 1, offset = -0.5;  // projector coordinate = scale * (decoded + offset)
  bool forward_distortion = false;  // projector: normalised = distort(linear normalised)
};

// Closest point on the camera ray to the projector ray, and the gap between them.
std::optional<cv::Vec3d> exactRayRay(const Hypothesis& h, cv::Point2d cam, cv::Point2d proj,
                                     double* gap) {
  const cv::Point2d cn = h.rig.camera.pixelToNormalized(cam);
  const CameraModel& P = h.rig.projector;
  const cv::Point2d lin((proj.x - P.cx()) / P.fx(), (proj.y - P.cy()) / P.fy());
  const cv::Point2d pn =
      h.forward_distortion ? P.distortNormalized(lin) : P.pixelToNormalized(proj);
  if (!std::isfinite(cn.x) || !std::isfinite(pn.x)) return std::nullopt;
  const cv::Vec3d r(cn.x, cn.y, 1);
  const cv::Vec3d d = h.rig.cam_to_proj.R.t() * cv::Vec3d(pn.x, pn.y, 1);
  const cv::Vec3d C = h.rig.cam_to_proj.centreOfTarget();
  const double a = r.dot(r), b = r.dot(d), c = d.dot(d), e = r.dot(-C), f = d.dot(-C);
  const double den = a * c - b * b;
  const double s = (b * f - c * e) / den, t = (a * f - b * e) / den;
  if (!(s > 0)) return std::nullopt;
  *gap = cv::norm(s * r - (C + t * d));
  return s * r;
}

struct PlateFit {
  double rms = 0, quadric = 0, gap = 0;  // mm; gap: median ray gap
};
PlateFit plateFit(const Sample& s, const Hypothesis& h, const DecodedView& dv, int v) {
  ProjectorCalibrationOptions opt;
  opt.sample_stride = 2;
  const auto dense =
      denseCorrespondences(s.camera.model, s.camera.views[v].board_to_device, s.board, dv, opt);
  std::vector<cv::Vec3d> pts;
  std::vector<double> gaps;
  for (const auto& px : dense.camera_px) {
    const int x = int(px.x), y = int(px.y);
    const double c = dv.col.at<float>(y, x), r = dv.row.at<float>(y, x);
    if (!std::isfinite(c) || !std::isfinite(r)) continue;
    double gap = 0;
    const auto X = exactRayRay(h, {double(x), double(y)},
                               {h.scale * (c + h.offset), h.scale * (r + h.offset)}, &gap);
    if (!X) continue;
    pts.push_back(*X);
    gaps.push_back(gap);
  }
  PlateFit f;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (pts.size() < 1000) return {kInf, kInf, kInf};  // the rays do not meet in front
  double dropped = 0;
  f.rms = planeRms(pts, &dropped, &f.quadric);
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  f.gap = gaps[gaps.size() / 2];
  return f;
}

TEST(CalibProjectorData, PlateConventionHypotheses) {
  const auto loaded = test::loadSample();
  ASSERT_TRUE(loaded) << loaded.error();
  const Sample* s = *loaded;
  PROCAM_SKIP_WITHOUT(s, "no ../shared/datasets/procam-calibration-sample");
  auto shipped = readRigCalibration(s->root / "calibration_result.xml");
  ASSERT_TRUE(shipped) << shipped.error();
  std::vector<Hypothesis> hs;
  hs.push_back({"as read (procam's conventions)", *shipped});
  hs.push_back({"projector distortion forward", *shipped, 1, -0.5, true});
  hs.push_back({"offset 0 (stripe centre)", *shipped, 1, 0.0});
  hs.push_back({"offset -1", *shipped, 1, -1.0});
  hs.push_back({"step 1 (1024x768 grid)", *shipped, 0.5, -0.5});
  {
    Hypothesis h{"R/T inverted (proj->cam)", *shipped};
    h.rig.cam_to_proj = shipped->cam_to_proj.inverse();
    hs.push_back(h);
  }
  auto reorder = [](CameraModel m, std::array<int, 5> from) {
    const auto d = m.dist;
    for (int i = 0; i < 5; ++i) m.dist[i] = d[from[static_cast<std::size_t>(i)]];
    return m;
  };
  {
    // File order read as (k1 k2 k3 p1 p2): OpenCV slot k1 k2 p1 p2 k3 takes file 0 1 3 4 2.
    Hypothesis h{"coefficients k1 k2 k3 p1 p2", *shipped};
    h.rig.camera = reorder(h.rig.camera, {0, 1, 3, 4, 2});
    h.rig.projector = reorder(h.rig.projector, {0, 1, 3, 4, 2});
    hs.push_back(h);
    Hypothesis g{"p1/p2 swapped", *shipped};
    g.rig.camera = reorder(g.rig.camera, {0, 1, 3, 2, 4});
    g.rig.projector = reorder(g.rig.projector, {0, 1, 3, 2, 4});
    hs.push_back(g);
  }
  {
    // Camera axes swapped, as if the model were for a (h, w) image: fx<->fy, cx<->cy, p1<->p2.
    Hypothesis h{"camera axes swapped (h, w)", *shipped};
    CameraModel& c = h.rig.camera;
    c.K = cv::Matx33d(shipped->camera.fy(), 0, shipped->camera.cy(), 0, shipped->camera.fx(),
                      shipped->camera.cx(), 0, 0, 1);
    std::swap(c.dist[2], c.dist[3]);
    hs.push_back(h);
  }
  {
    // kamino410/procam-calibration sample_data/calibration_result.xml at commit ccf1cd8 (the
    // tool's result for these captures before the shipped one): projector on the 1024x768 grid.
    Hypothesis h{"tool's earlier result (ccf1cd8)", *shipped, 0.5, -0.5};
    h.rig.camera.K = cv::Matx33d(3452.3925043820541, 0, 587.17293548751081, 0, 3449.9238514145177,
                                 521.44584351677747, 0, 0, 1);
    h.rig.camera.dist = {-0.22226262394695023,
                         -0.86643245814333847,
                         -7.2788770530214024e-04,
                         -1.6884096076331776e-03,
                         3.1325279903261229,
                         0,
                         0,
                         0};
    h.rig.projector.K = cv::Matx33d(1947.1580358005776, 0, 448.86352818582651, 0,
                                    1933.9921868258650, 719.97491495896850, 0, 0, 1);
    h.rig.projector.dist = {-9.1225544619473811e-02,
                            1.1448484379457189,
                            -2.2695481204305611e-03,
                            -9.3122930706712719e-03,
                            -7.7979215526213101,
                            0,
                            0,
                            0};
    h.rig.cam_to_proj.R =
        cv::Matx33d(9.9907285987354599e-01, 1.4557727243630254e-02, -4.0515345754343485e-02,
                    -1.2066270640731059e-02, 9.9806034607269800e-01, 6.1073322408977587e-02,
                    4.1325848774327253e-02, -6.0527829754141671e-02, 9.9731066175406702e-01);
    h.rig.cam_to_proj.T = {3.9063112241968604e+01, -2.7826448275591372e+02,
                           -6.1947382152593086e+01};
    hs.push_back(h);
  }
  // Per hypothesis and pose: plane RMS with sub-pixel and integer decoding, RMS about a quadric
  // (sub-pixel) and the median ray gap (sub-pixel), all in mm.
  const auto used = s->camera.usedViews();
  std::vector<std::vector<PlateFit>> sub(hs.size()), integer(hs.size());
  for (std::size_t k = 0; k < hs.size(); ++k) {
    std::string line[4];
    for (int v : used) {
      sub[k].push_back(plateFit(*s, hs[k], s->subpixel[static_cast<std::size_t>(v)], v));
      integer[k].push_back(plateFit(*s, hs[k], s->integer[static_cast<std::size_t>(v)], v));
      const PlateFit &f = sub[k].back(), &i = integer[k].back();
      for (int m = 0; m < 4; ++m) {
        const double x = m == 0 ? f.rms : m == 1 ? i.rms : m == 2 ? f.quadric : f.gap;
        char cell[16] = "      -";
        if (std::isfinite(x)) std::snprintf(cell, sizeof cell, " %6.2f", x);
        line[m] += cell;
      }
    }
    std::printf("%-34s sub%s | int%s | quad%s | gap%s\n", hs[k].name.c_str(), line[0].c_str(),
                line[1].c_str(), line[2].c_str(), line[3].c_str());
  }
  // No convention read differently flattens the shipped calibration's plates: every alternative
  // is as bent or worse on every pose (the offsets move a plate by 0.01 mm at most).
  for (std::size_t k = 1; k + 1 < hs.size(); ++k)
    for (std::size_t v = 0; v < used.size(); ++v)
      EXPECT_GE(sub[k][v].rms, sub[0][v].rms - 0.02) << hs[k].name << ", pose " << used[v];
  // The tool's own earlier calibration of the same captures, read with the same conventions,
  // meets the goal on every pose: the captures, the decoding and the triangulation are
  // not what bends the plates; the shipped file's numbers are (docs/calibration.md).
  const std::size_t earlier = hs.size() - 1;
  for (std::size_t v = 0; v < used.size(); ++v) {
    EXPECT_LE(integer[earlier][v].rms, 3.5) << "pose " << used[v];
    EXPECT_LE(sub[earlier][v].rms, 1.5) << "pose " << used[v];
    EXPECT_LT(sub[earlier][v].gap, sub[0][v].gap) << "pose " << used[v];
  }
}

}  // namespace
}  // namespace procam::vision
