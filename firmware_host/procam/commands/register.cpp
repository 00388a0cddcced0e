// procam register: zips clouds (or two cameras' code maps) into one model (vision/registration).
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/numbers.hpp"
#include "firmware_host/cli/output_paths.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "vision/map_io.hpp"
#include "vision/model_io.hpp"
#include "vision/ply_io.hpp"
#include "vision/registration.hpp"

namespace {

namespace pv = procam::vision;

void printPose(const char* what, const pv::Pose& p) {
  const cv::Vec3d r = p.rodrigues();
  std::printf("%s: rotation %.4f deg about (%.4f %.4f %.4f), translation (%.3f %.3f %.3f) mm\n",
              what, cv::norm(r) * 180 / CV_PI, r[0], r[1], r[2], p.T[0], p.T[1], p.T[2]);
}

// "col.tiff,row.tiff,points.tiff"
std::expected<pv::CodedView, std::string> readView(const std::string& spec) {
  std::vector<std::string> parts;
  std::stringstream ss(spec);
  for (std::string s; std::getline(ss, s, ',');) parts.push_back(s);
  if (parts.size() != 3)
    return std::unexpected("'" + spec + "' names " + std::to_string(parts.size()) +
                           " files, expected COL,ROW,POINTS");
  pv::CodedView v;
  auto col = pv::readMap(parts[0]);
  if (!col) return std::unexpected(col.error());
  auto row = pv::readMap(parts[1]);
  if (!row) return std::unexpected(row.error());
  auto pts = pv::readPointMap(parts[2]);
  if (!pts) return std::unexpected(pts.error());
  v.col = *col;
  v.row = *row;
  v.points = *pts;
  return v;
}

int runRegister(int argc, char** argv) {
  procam::cli::ArgParser args(
      argv[0],
      "Registers the depth of several cameras into one model and writes it as binary PLY.\n"
      "  --clouds A.ply B.ply ...   point-to-plane ICP of each cloud to the model so far, from\n"
      "                             the clouds' own frames (already roughly aligned, e.g. by the\n"
      "                             calibrated poses); the model is in A's frame.\n"
      "  --codes-a C,R,P --codes-b C,R,P   two cameras' decoded column/row maps and point maps\n"
      "                             of one projector: shared codes, RANSAC, then ICP; the model\n"
      "                             is in B's frame. Needs no prior pose.\n"
      "Overlapping surfaces are fused, not doubled. Prints transforms, RMS and inliers.");
  std::optional<std::string> clouds_first, codes_a, codes_b;
  std::string out_text;
  pv::RegistrationOptions ro;
  args.option("--clouds", "FILE", "first cloud (PLY); more clouds follow as arguments",
              clouds_first);
  args.option("--codes-a", "C,R,P", "camera A: column map, row map, point map (TIFF)", codes_a);
  args.option("--codes-b", "C,R,P", "camera B: column map, row map, point map (TIFF)", codes_b);
  args.option("--max-distance", "MM", "ICP's initial pairing distance in mm",
              ro.icp.max_distance_mm,
              procam::cli::decimal(0, std::numeric_limits<double>::infinity(),
                                   "a positive number of mm", procam::cli::Ends::kOpen),
              procam::cli::byDefault("60"));
  args.option("--out", "FILE", "merged model (PLY)", out_text, procam::cli::required());
  args.positional("FILE", "further clouds");
  if (auto rc = args.parse(argc, argv)) return *rc;
  const std::string prog = args.program();
  auto bad = [&](const std::string& msg) {
    procam::cli::printError(prog, msg);
    return procam::cli::kExitBadInput;
  };
  const bool codes = codes_a || codes_b;
  if (codes == clouds_first.has_value())
    return bad("give either --clouds A.ply B.ply ... or --codes-a and --codes-b");
  const std::filesystem::path out = out_text;
  pv::PointCloud model;
  {
    std::vector<procam::cli::PathArg> inputs;
    if (clouds_first) inputs.push_back({"--clouds", *clouds_first});
    for (const auto& p : args.positionals()) inputs.push_back({"--clouds", p});
    for (const auto* spec : {&codes_a, &codes_b})
      if (*spec) {
        std::stringstream ss(**spec);
        for (std::string part; std::getline(ss, part, ',');)
          inputs.push_back({spec == &codes_a ? "--codes-a" : "--codes-b", part});
      }
    if (auto clash = procam::cli::overlappingPaths({{"--out", out}}, inputs)) return bad(*clash);
    if (auto wrong = procam::cli::wrongExtension({"--out", out}, {".ply"}, "a binary PLY cloud"))
      return bad(*wrong);
  }

  if (codes) {
    if (!codes_a || !codes_b) return bad("--codes-a and --codes-b go together");
    if (!args.positionals().empty()) return bad("unexpected arguments after the code maps");
    auto a = readView(*codes_a);
    if (!a) return bad("--codes-a: " + a.error());
    auto b = readView(*codes_b);
    if (!b) return bad("--codes-b: " + b.error());
    std::fprintf(stderr, "matching codes and fitting...\n");
    auto r = pv::registerFromCodes(*a, *b, std::nullopt, ro);
    if (!r) return bad(r.error());
    std::printf("shared code cells %zu, RANSAC inliers %zu (rms %.3f mm)\n", r->code_pairs,
                r->code_inliers, r->code_rms_mm);
    std::printf(
        "ICP: %d iterations, %zu pairs (%.0f%% overlap), rms %.3f mm, point-to-plane rms "
        "%.3f mm%s\n",
        r->icp.iterations, r->icp.pairs, 100 * r->icp.overlap, r->icp.rms_mm, r->icp.plane_rms_mm,
        r->icp.converged ? "" : " (not converged)");
    printPose("camera A -> camera B", r->a_to_b);
    model = pv::cloudFromPointMap(b->points);
    pv::PointCloud add = pv::cloudFromPointMap(a->points);
    pv::transformCloud(add, r->a_to_b.R, r->a_to_b.T);
    const std::size_t fused = pv::mergeInto(model, add);
    std::printf("merged: %zu points (%zu fused where the views overlap)\n", model.size(), fused);
  } else {
    std::vector<std::string> files{*clouds_first};
    for (const auto& p : args.positionals()) files.push_back(p);
    if (files.size() < 2) return bad("--clouds: one cloud given, expected at least two");
    std::vector<pv::PointCloud> clouds;
    for (const auto& f : files) {
      auto c = pv::readPly(f);
      if (!c) return bad("--clouds: " + c.error());
      if (c->cloud.points.empty()) return bad("--clouds: " + f + ": no points");
      clouds.push_back(std::move(c->cloud));
    }
    model = clouds[0];
    if (!model.hasNormals()) pv::estimateNormals(model);
    for (std::size_t i = 1; i < clouds.size(); ++i) {
      std::fprintf(stderr, "registering %s (%zu/%zu)...\n", files[i].c_str(), i, clouds.size() - 1);
      auto r = pv::registerClouds(clouds[i], model, pv::Pose{}, ro);
      if (!r) return bad(files[i] + ": " + r.error());
      std::printf(
          "%s: %d iterations, %zu pairs (%.0f%% overlap), rms %.3f mm, point-to-plane "
          "rms %.3f mm%s\n",
          files[i].c_str(), r->icp.iterations, r->icp.pairs, 100 * r->icp.overlap, r->icp.rms_mm,
          r->icp.plane_rms_mm, r->icp.converged ? "" : " (not converged)");
      printPose((files[i] + " -> model").c_str(), r->a_to_b);
      pv::PointCloud add = clouds[i];
      if (!add.hasNormals()) pv::estimateNormals(add);
      pv::transformCloud(add, r->a_to_b.R, r->a_to_b.T);
      const std::size_t fused = pv::mergeInto(model, add);
      std::printf("merged: %zu points (%zu fused)\n", model.size(), fused);
    }
  }
  auto w = pv::writeCloudPly(out, model);
  if (!w) {
    procam::cli::printError(prog, w.error());
    return procam::cli::kExitFailure;
  }
  std::printf("wrote %s\n", out.string().c_str());
  return procam::cli::kExitOk;
}

}  // namespace

PROCAM_COMMAND("register", "zip clouds or two cameras' code maps into one model (ICP, RANSAC)",
               runRegister);
