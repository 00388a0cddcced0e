#pragma once
// One camera-projector pair of the surface model against the simulated office's truth, per
// installation surface: how many pixels decoded a code where the projector really lights the
// point (and where it lights nothing), the decoded code's error against the true projector
// pixel, how many wrong codes the ray-gap test rejects and how many it lets through, and the
// depth error of the pair's own triangulated points. It tells a decoding problem (wrong codes,
// low contrast, light of another projector), a table problem (right codes, wrong depth) and a
// fusion problem (every pair right, the fused model wrong) apart.
#include <cstddef>
#include <expected>
#include <string>
#include <vector>

#include "firmware_host/rig_calibration/unit_calibration.hpp"
#include "firmware_host/surface_model/surface_model.hpp"
#include "hw/sim/light_transport.hpp"

namespace procam::unit {

struct PairSurfaceTruth {
  std::string surface;      // "object.part", or "all"
  std::size_t decoded = 0;  // pixels with a code (both axes when rows are decoded), off edges
  std::size_t unlit = 0;    // of them: the truth says this projector lights nothing there
  // Of the unlit: points kept by the gap test that are more than kFarDepthMm off the true depth.
  // Light spread by the lens past a beam or shadow edge decodes the edge's code, which lands
  // within millimetres; a code from another projector's light or from a surface that has since
  // moved lands anywhere.
  std::size_t unlit_far = 0;
  std::size_t lit = 0;           // decoded - unlit
  double code_rms_px = 0;        // over lit: |decoded - true projector pixel|
  std::size_t wrong = 0;         // lit with a code error over kWrongCodePx
  std::size_t gap_cut = 0;       // lit whose ray gap exceeds the model's limit (rejected by fusion)
  std::size_t wrong_kept = 0;    // wrong codes the gap test lets through
  double mean_gap_mm = 0;        // over lit, ray-ray pairs only
  std::size_t depth_pixels = 0;  // lit points within the gap limit, compared in depth
  double depth_rms_mm = 0, depth_p99_mm = 0;  // of those: camera z against the true depth
};

struct PairTruthReport {
  std::string camera, projector;
  std::vector<PairSurfaceTruth> surfaces;  // by name; fewer than min_pixels decoded left out
  PairSurfaceTruth all;
};

// Twice the stripe-centre quantisation's extreme (0.5 px an axis): a code further off than this
// is a wrong decode, not noise.
inline constexpr double kWrongCodePx = 2.0;
// Ten times the noisiest pair's depth RMS: a point this far off is not noise.
inline constexpr double kFarDepthMm = 25.0;

// `maps` against the truth `light` holds now for its camera, triangulated through the pair's
// table from `calibration`. The calibration is the unit's (true devices in a test that wants
// the decoding alone judged).
std::expected<PairTruthReport, std::string> pairTruthInSimulation(
    hw::sim::LightTransport& light, const UnitCalibration& calibration, const CodeMaps& maps,
    double max_gap_mm, std::size_t min_pixels = 50);

// Markdown: one row per pair and surface.
std::string pairTruthTable(const std::vector<PairTruthReport>& reports);

}  // namespace procam::unit
