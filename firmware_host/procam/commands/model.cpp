// procam model: organised point maps -> the simplified display-surface mesh (vision/simplify).
#include <cstdio>
#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/output_paths.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "vision/model_io.hpp"
#include "vision/model_units.hpp"
#include "vision/obj_io.hpp"
#include "vision/output_set.hpp"
#include "vision/ply_io.hpp"
#include "vision/simplify.hpp"
#include "vision/simplify_deviation.hpp"

namespace {

namespace pv = procam::vision;

// --epsilon as vision reads lengths; its message keeps vision's words after the option.
std::expected<double, std::string> lengthMm(const std::string& opt, const std::string& text) {
  auto mm = pv::parseLengthMm(text);
  if (!mm) return std::unexpected(opt + ": " + mm.error());
  return *mm;
}

int runModel(int argc, char** argv) {
  procam::cli::ArgParser args(
      argv[0],
      "Simplifies organised point maps (3-channel float TIFF from procam triangulate) into one\n"
      "triangle mesh whose distance to every input point on a surface is at most epsilon.\n"
      "Depth discontinuities stay open. Several maps (in one frame) go into one mesh.\n"
      "Prints points in, triangles out, elimination and the max and RMS deviation.");
  std::string first_map, out_text;
  std::optional<std::string> report;
  double eps = 0;
  args.option("--points", "FILE", "point map (TIFF); more maps may follow as arguments", first_map,
              procam::cli::required());
  args.option("--epsilon", "LENGTH", "maximum deviation, e.g. 1mm, 0.5mm", eps, lengthMm,
              procam::cli::byDefault("1mm"));
  args.option("--out", "FILE", "mesh file: .ply (binary) or .obj", out_text,
              procam::cli::required());
  args.option("--report", "FILE", "deviation heat map of the first map (PNG)", report);
  args.positional("FILE", "further point maps");
  if (auto rc = args.parse(argc, argv)) return *rc;

  const std::string prog = args.program();
  const std::filesystem::path out = out_text;
  const std::string ext = out.extension().string();
  for (const auto& wrong :
       {procam::cli::wrongExtension({"--out", out}, {".ply", ".obj"}, "a binary PLY or OBJ mesh"),
        report ? procam::cli::wrongExtension({"--report", *report}, {".png"}, "a PNG picture")
               : std::nullopt})
    if (wrong) {
      procam::cli::printError(prog, *wrong);
      return procam::cli::kExitBadInput;
    }
  std::vector<std::string> files{first_map};
  for (const auto& p : args.positionals()) files.push_back(p);

  {
    std::vector<procam::cli::PathArg> inputs, written = {{"--out", out}};
    for (const auto& f : files) inputs.push_back({"--points", f});
    if (report) written.push_back({"--report", *report});
    if (auto clash = procam::cli::overlappingPaths(written, inputs)) {
      procam::cli::printError(prog, *clash);
      return procam::cli::kExitBadInput;
    }
  }
  // Read everything first: a bad file fails the run before any work or output.
  std::vector<cv::Mat> maps;
  for (const auto& f : files) {
    auto m = pv::readPointMap(f);
    if (!m) {
      procam::cli::printError(prog, "--points: " + m.error());
      return procam::cli::kExitBadInput;
    }
    maps.push_back(*m);
  }

  pv::TriangleMesh mesh;
  std::size_t points = 0, uncovered = 0;
  double max_dev = 0, sum2 = 0;
  cv::Mat first_deviation;
  for (std::size_t i = 0; i < maps.size(); ++i) {
    pv::SimplifyOptions o;
    o.epsilon_mm = eps;
    o.progress = [&](double f) {
      std::fprintf(stderr, "\r%s: map %zu/%zu %3.0f%%", files[i].c_str(), i + 1, maps.size(),
                   100 * f);
    };
    auto r = pv::simplifyPointMap(maps[i], o);
    std::fputc('\n', stderr);
    if (!r) {
      procam::cli::printError(prog, files[i] + ": " + r.error());
      return procam::cli::kExitBadInput;
    }
    const int base = int(mesh.vertices.size());
    mesh.vertices.insert(mesh.vertices.end(), r->mesh.vertices.begin(), r->mesh.vertices.end());
    for (const auto& f : r->mesh.faces) mesh.faces.push_back(f + cv::Vec3i::all(base));
    const std::size_t covered = r->stats.points_in - r->stats.uncovered;
    points += r->stats.points_in;
    uncovered += r->stats.uncovered;
    max_dev = std::max(max_dev, r->stats.max_deviation_mm);
    sum2 += r->stats.rms_deviation_mm * r->stats.rms_deviation_mm * double(covered);
    if (i == 0) first_deviation = r->deviation;
  }
  // The mesh and its report together or not at all.
  pv::OutputSet outputs;
  auto failWrite = [&](const std::string& msg) {
    procam::cli::printError(prog, outputs.inTargetsWords(msg));
    return procam::cli::kExitFailure;
  };
  const std::filesystem::path mesh_file = outputs.stage(out);
  auto written =
      ext == ".ply" ? pv::writeMeshPly(mesh_file, mesh) : pv::writeMeshObj(mesh_file, mesh);
  if (!written) return failWrite(written.error());
  if (report)
    if (auto w = pv::writeImageAtomically(outputs.stage(*report),
                                          pv::deviationHeatMap(first_deviation, eps));
        !w)
      return failWrite("--report: " + w.error());
  if (auto w = outputs.commit(); !w) return failWrite(w.error());
  const double covered = double(points - uncovered);
  std::printf("points in        %zu\n", points);
  std::printf("vertices out     %zu\n", mesh.vertices.size());
  std::printf("triangles out    %zu\n", mesh.faces.size());
  std::printf("eliminated       %.2f%%\n",
              points ? 100.0 * (1.0 - double(mesh.vertices.size()) / double(points)) : 0.0);
  std::printf("max deviation    %.3f mm (epsilon %.3f mm)\n", max_dev, eps);
  std::printf("rms deviation    %.3f mm\n", covered > 0 ? std::sqrt(sum2 / covered) : 0.0);
  std::printf("not on a surface %zu points (isolated pixels, grazing slivers)\n", uncovered);
  std::printf("wrote            %s\n", out.string().c_str());
  return procam::cli::kExitOk;
}

}  // namespace

PROCAM_COMMAND("model", "simplify point maps into the surface mesh (max deviation epsilon)",
               runModel);
