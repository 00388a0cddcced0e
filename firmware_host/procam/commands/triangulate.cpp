// procam scan: decodes one folder of structured-light captures and triangulates every decoded
// camera pixel with a calibration, through the per-pixel triangulation table. Writes a binary PLY
// (grey from the white frame, ray gap per point) and optionally the organised point map and the
// depth as 32-bit float TIFF, and beside the cloud every number the run used (<cloud>.scan.yml).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/choices.hpp"
#include "firmware_host/cli/code_options.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/output_paths.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "firmware_host/cli/run_summary.hpp"
#include "sched/monotonic_clock.hpp"
#include "vision/calib_io.hpp"
#include "vision/code_pattern.hpp"
#include "vision/decoder.hpp"
#include "vision/map_io.hpp"
#include "vision/model_io.hpp"
#include "vision/output_set.hpp"
#include "vision/sequence_layout.hpp"
#include "vision/triangulation_io.hpp"
#include "vision/triangulation_table.hpp"

namespace procam {
namespace {

namespace fs = std::filesystem;

double secondsSince(const sched::MonotonicClock& clock, sched::TimePoint start) {
  return static_cast<double>(sched::toNanos(clock.now()) - sched::toNanos(start)) * 1e-9;
}

// Depth as a false-colour PNG for people to look at (--depth-png): turbo colour map from the 2nd
// to the 98th percentile of the valid depths (near = red, far = blue), black where invalid, and
// the range in the corner.
cv::Mat depthPreview(const cv::Mat& points) {
  cv::Mat depth;
  cv::extractChannel(points, depth, 2);
  std::vector<float> z;
  z.reserve(depth.total());
  for (auto it = depth.begin<float>(); it != depth.end<float>(); ++it)
    if (std::isfinite(*it)) z.push_back(*it);
  cv::Mat img(depth.size(), CV_8UC3, cv::Scalar::all(0));
  if (z.empty()) return img;
  auto pct = [&](double f) {
    auto at = z.begin() + static_cast<std::ptrdiff_t>(f * static_cast<double>(z.size() - 1));
    std::nth_element(z.begin(), at, z.end());
    return static_cast<double>(*at);
  };
  const double lo = pct(0.02), hi = std::max(pct(0.98), lo + 1e-3);
  cv::Mat scaled;
  // Far is 0 (blue in turbo), near 255 (red).
  depth.convertTo(scaled, CV_8U, -255.0 / (hi - lo), 255.0 * hi / (hi - lo));
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_TURBO);
  colour.copyTo(img, depth == depth);  // NaN != NaN: invalid pixels stay black
  char text[96];
  std::snprintf(text, sizeof text, "depth %.0f (red) .. %.0f (blue) mm", lo, hi);
  const int thick = std::max(1, img.cols / 640);
  cv::putText(img, text, {10, 24 * thick}, cv::FONT_HERSHEY_SIMPLEX, 0.5 * thick,
              cv::Scalar::all(255), thick, cv::LINE_AA);
  return img;
}

int runScan(int argc, char** argv) {
  cli::ArgParser args(argv[0],
                      "Decodes a folder of structured-light captures and triangulates it with a "
                      "calibration (any layout procam reads: docs/calibration.md). Points are in "
                      "the camera frame, millimetres. With columns and rows each point is where "
                      "the camera ray passes closest to the projector ray (ray gap in the PLY); "
                      "with one axis, the camera ray meets that projector column's (row's) "
                      "surface.");
  std::string calib, images, out;
  std::optional<std::string> depth, points, depth_png;
  cli::CodeArgs code_args;
  vision::DecodeOptions options;
  vision::TriangulationAxis axis{};
  args.option("--calib", "FILE", "calibration file", calib, cli::required())
      .option("--images", "DIR", "capture folder", images, cli::required());
  cli::declareDecodeOptions(args, code_args, options);
  args.option("--triangulate", "MODE",
              "both (ray-ray), cols or rows (ray-plane); default: what the code has (both when it "
              "has columns and rows, else its one axis)",
              axis,
              cli::oneOf<vision::TriangulationAxis>({{"both", vision::TriangulationAxis::kBoth},
                                                     {"cols", vision::TriangulationAxis::kColumns},
                                                     {"rows", vision::TriangulationAxis::kRows}}))
      .option("--out", "FILE", "binary PLY point cloud", out, cli::required())
      .option("--depth", "FILE", "also write depth (Z) as 32-bit float TIFF", depth)
      .option("--points", "FILE", "also write the organised XYZ map as 32-bit float TIFF", points)
      .option("--depth-png", "FILE", "also write depth as a false-colour PNG to look at",
              depth_png);
  if (auto rc = args.parse(argc, argv)) return *rc;
  auto fail = [&](int code, const std::string& msg) {
    procam::cli::printError(argv[0], msg);
    return code;
  };
  const sched::MonotonicClock clock;
  const sched::TimePoint start = clock.now();

  auto code = cli::codeFromArgs(code_args);
  if (!code) return fail(cli::kExitBadInput, code.error());
  const vision::CodeSpec* spec = &code->spec;
  const std::vector<vision::FrameTag>* frames = &code->frames;
  const bool has_cols = spec->axis(vision::Axis::kCols).present;
  const bool has_rows = spec->axis(vision::Axis::kRows).present;
  // A column-only rig (a LightCrafter's 10 column bits) should not need --triangulate cols.
  if (!args.has("--triangulate"))
    axis = has_cols && has_rows ? vision::TriangulationAxis::kBoth
           : has_cols           ? vision::TriangulationAxis::kColumns
                                : vision::TriangulationAxis::kRows;
  const std::string mode = axis == vision::TriangulationAxis::kBoth      ? "both"
                           : axis == vision::TriangulationAxis::kColumns ? "cols"
                                                                         : "rows";
  if ((axis != vision::TriangulationAxis::kRows && !has_cols) ||
      (axis != vision::TriangulationAxis::kColumns && !has_rows))
    return fail(cli::kExitBadInput,
                "--triangulate " + mode + " needs " +
                    (axis == vision::TriangulationAxis::kBoth ? std::string("columns and rows")
                     : has_rows                               ? std::string("columns")
                                                              : std::string("rows")) +
                    ", but the code has only " + (has_cols ? "columns" : "rows") +
                    "; expected --triangulate " + (has_cols ? "cols" : "rows") +
                    " or no --triangulate (it defaults to what the code has)");
  const fs::path summary_path = cli::summaryBeside(out, "scan");
  std::vector<fs::path> outs = {out, summary_path};
  for (const auto* extra : {&depth, &points, &depth_png})
    if (*extra) outs.emplace_back(**extra);
  std::error_code ec;
  for (const auto& o : outs)
    if (!o.parent_path().empty() && !fs::is_directory(o.parent_path(), ec))
      return fail(cli::kExitBadInput, o.parent_path().string() + ": no such folder for output");

  {
    // Before anything is read: an output on an input would destroy it.
    std::vector<cli::PathArg> inputs = {{"--calib", calib}, {"--layout", code_args.layout}};
    if (auto listed = vision::listImages(images)) addInputs(inputs, "--images", *listed);
    std::vector<cli::PathArg> written = {{"--out", out}, {"--out", summary_path}};
    if (depth) written.push_back({"--depth", *depth});
    if (points) written.push_back({"--points", *points});
    if (depth_png) written.push_back({"--depth-png", *depth_png});
    if (auto clash = cli::overlappingPaths(written, inputs))
      return fail(cli::kExitBadInput, *clash);
    const std::vector<std::string> tiff = {".tif", ".tiff"};
    for (const cli::PathArg& o : written) {
      if (o.path == summary_path) continue;  // named by the program, not the user
      if (auto wrong = o.option == "--out" ? cli::wrongExtension(o, {".ply"}, "binary PLY")
                       : o.option == "--depth-png"
                           ? cli::wrongExtension(o, {".png"}, "PNG")
                           : cli::wrongExtension(o, tiff, "a 32-bit float TIFF"))
        return fail(cli::kExitBadInput, *wrong);
    }
  }
  auto rig = vision::readRigCalibration(calib);
  if (!rig) return fail(cli::kExitBadInput, rig.error());
  // The projector's size bounds the coordinates the table accepts; some layouts do not store it.
  if (rig->projector.size.area() == 0) rig->projector.size = spec->projectorSize();

  const fs::path dir = images;
  auto files = vision::listImages(dir);
  if (!files) return fail(cli::kExitBadInput, files.error());
  if (files->size() != frames->size())
    return fail(cli::kExitBadInput, dir.string() + ": " + std::to_string(files->size()) +
                                        " images, expected " + std::to_string(frames->size()) +
                                        " for layout '" + code_args.layout + "'");
  const sched::TimePoint read_start = clock.now();
  auto captures = vision::readCaptures(*files);
  if (!captures) return fail(cli::kExitBadInput, captures.error());
  const double read_s = secondsSince(clock, read_start);
  const cv::Size size = captures->front().size();
  if (size != rig->camera.size)
    return fail(cli::kExitBadInput, dir.string() + ": images are " + std::to_string(size.width) +
                                        "x" + std::to_string(size.height) +
                                        " but the calibration's camera is " +
                                        std::to_string(rig->camera.size.width) + "x" +
                                        std::to_string(rig->camera.size.height));
  const sched::TimePoint decode_start = clock.now();
  auto maps = vision::decode(*spec, *frames, *captures, options);
  if (!maps) return fail(cli::kExitBadInput, maps.error());
  const double decode_s = secondsSince(clock, decode_start);
  const sched::TimePoint table_start = clock.now();
  auto table = vision::TriangulationTable::build(*rig);
  if (!table) return fail(cli::kExitBadInput, table.error());
  const double table_s = secondsSince(clock, table_start);
  cv::Mat xyz, gap;
  const sched::TimePoint tri_start = clock.now();
  auto tri = table->triangulate(maps->col, maps->row, axis, xyz,
                                axis == vision::TriangulationAxis::kBoth ? &gap : nullptr);
  if (!tri) return fail(cli::kExitBadInput, tri.error());
  const double tri_s = secondsSince(clock, tri_start);

  cv::Mat grey;
  for (std::size_t i = 0; i < frames->size(); ++i)
    if ((*frames)[i].role == vision::FrameRole::kWhite) grey = (*captures)[i];
  if (!grey.empty() && grey.depth() != CV_8U) grey.convertTo(grey, CV_8U, 1.0 / 257);
  // All four files or none: a depth picture that fails must not leave the cloud behind.
  vision::OutputSet outputs;
  auto failWrite = [&](const std::string& msg) {
    return fail(cli::kExitFailure, outputs.inTargetsWords(msg));
  };
  if (points)
    if (auto w = vision::writePointMapTiff(outputs.stage(*points), xyz); !w)
      return failWrite(w.error());
  if (depth)
    if (auto w = vision::writeDepthTiff(outputs.stage(*depth), xyz); !w)
      return failWrite(w.error());
  vision::PlyExtras extras;
  if (!grey.empty()) extras.colour = &grey;
  if (!gap.empty()) extras.ray_gap = &gap;
  auto n = vision::writePly(outputs.stage(out), xyz, extras);
  if (!n) return failWrite(n.error());
  if (depth_png)
    if (auto w = vision::writeImageAtomically(outputs.stage(*depth_png), depthPreview(xyz)); !w)
      return failWrite(w.error());

  std::vector<float> gaps;
  if (!gap.empty())
    for (int i = 0; i < static_cast<int>(gap.total()); ++i)
      if (std::isfinite(gap.at<float>(i))) gaps.push_back(gap.at<float>(i));
  double median_gap = std::numeric_limits<double>::quiet_NaN();
  if (!gaps.empty()) {
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    median_gap = gaps[gaps.size() / 2];
  }
  // Every number the run used, beside the cloud, in place with it or not at all.
  cli::RunSummary summary("scan");
  summary.add("calib", calib).add("images", images).add("width", size.width);
  summary.add("height", size.height).addDecoding(code_args, *code, options);
  summary.add("triangulate", mode)
      .add("valid_fraction", maps->validFraction())
      .add("valid_pixels", cv::countNonZero(maps->mask))
      .add("points", static_cast<int>(*n));
  if (!gaps.empty()) summary.add("median_ray_gap_mm", median_gap);
  summary.add("read_ms", read_s * 1e3)
      .add("decode_ms", decode_s * 1e3)
      .add("table_ms", table_s * 1e3)
      .add("triangulation_ms", tri_s * 1e3)
      .add("total_ms", secondsSince(clock, start) * 1e3);
  if (auto w = summary.stage(outputs, summary_path); !w) return failWrite(w.error());
  if (auto w = outputs.commit(); !w) return fail(cli::kExitFailure, w.error());

  std::printf("%zu points from %dx%d (%.2f%% decoded), triangulated %s\n", *n, size.width,
              size.height, 100.0 * maps->validFraction(), mode.c_str());
  std::printf("code: %s, %d+%d bits, step %d; %s\n", vision::familyName(spec->family()),
              spec->axis(vision::Axis::kCols).bits, spec->axis(vision::Axis::kRows).bits,
              spec->params().step, cli::decisionWords(options).c_str());
  if (!gaps.empty()) std::printf("median ray gap %.3f mm\n", median_gap);
  std::printf(
      "time: read %.1f ms, decode %.1f ms, table %.3f s, triangulation %.1f ms, total %.2f s\n",
      read_s * 1e3, decode_s * 1e3, table_s, tri_s * 1e3, secondsSince(clock, start));
  std::printf("wrote %s and %s\n", out.c_str(), summary_path.string().c_str());
  return cli::kExitOk;
}

}  // namespace
}  // namespace procam

PROCAM_COMMAND("scan", "decode captures and triangulate them into a point cloud", procam::runScan);
