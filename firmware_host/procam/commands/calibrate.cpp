// procam calibrate: calibrates a camera and a projector together from structured-light captures
// of a calibration board (one folder per board pose), and writes the rig as OpenCV FileStorage
// YAML, with every number the run used beside it (<out>.calibrate.yml). The method is in
// docs/calibration.md; nothing is written unless everything succeeds.
#include <unistd.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/code_options.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/numbers.hpp"
#include "firmware_host/cli/output_paths.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "firmware_host/cli/run_summary.hpp"
#include "sched/monotonic_clock.hpp"
#include "vision/calib_board.hpp"
#include "vision/calib_camera.hpp"
#include "vision/calib_io.hpp"
#include "vision/calib_projector.hpp"
#include "vision/code_pattern.hpp"
#include "vision/decoder.hpp"
#include "vision/map_io.hpp"
#include "vision/output_set.hpp"
#include "vision/sequence_layout.hpp"

namespace procam {
namespace {

namespace fs = std::filesystem;

void progressBar(const char* what, std::size_t done, std::size_t total) {
  if (!isatty(STDERR_FILENO)) return;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(kWidth * done / std::max<std::size_t>(total, 1));
  std::fprintf(stderr, "\r%-10s [%.*s%*s] %zu/%zu", what, filled, "##############################",
               kWidth - filled, "", done, total);
  if (done == total) std::fputc('\n', stderr);
}

// One PNG per used view for --report: the white frame, the decoded pixels tinted blue (coverage of
// the projector calibration), every detected corner (green) and its residual against the
// calibrated camera drawn 50x longer (red), with the view's RMS figures. Residuals are easier to
// judge in the image (a pattern across the board means a lens term is missing; one corner off, a
// bad detection) than as numbers.
cv::Mat viewReport(const vision::BoardSpec& board, const vision::CameraCalibration& camera,
                   const vision::CalibrationView& view, const vision::ProCamViewReport* pv,
                   const cv::Mat& white, const vision::DecodedView& decoded) {
  constexpr double kScale = 50.0;
  cv::Mat grey8 = white;
  if (grey8.depth() != CV_8U) white.convertTo(grey8, CV_8U, 1.0 / 257);
  cv::Mat img;
  cv::cvtColor(grey8, img, cv::COLOR_GRAY2BGR);
  // Coverage: decoded in both axes.
  const cv::Mat decoded_mask = (decoded.col == decoded.col) & (decoded.row == decoded.row);
  cv::Mat tint(img.size(), img.type(), cv::Scalar(255, 96, 0));
  cv::Mat blended;
  cv::addWeighted(img, 0.65, tint, 0.35, 0.0, blended);
  blended.copyTo(img, decoded_mask);
  const std::vector<cv::Point3f> object = board.objectPoints();
  const int thick = std::max(1, img.cols / 640);
  for (std::size_t k = 0; k < view.corners.size() && k < object.size(); ++k) {
    const cv::Vec3d X = view.board_to_device.apply(cv::Vec3d(object[k].x, object[k].y, 0.0));
    const cv::Point2d p = camera.model.project(X);
    const cv::Point2d c(view.corners[k].x, view.corners[k].y);
    cv::circle(img, c, 3 * thick, cv::Scalar(0, 220, 0), thick, cv::LINE_AA);
    if (std::isfinite(p.x) && std::isfinite(p.y))
      cv::line(img, c, c + (p - c) * kScale, cv::Scalar(0, 0, 255), thick, cv::LINE_AA);
  }
  char text[256];
  std::snprintf(text, sizeof text, "%s  camera %.3f px (residuals x%.0f)", view.name.c_str(),
                view.rms_px, kScale);
  std::vector<std::string> lines = {text};
  if (pv) {
    std::snprintf(text, sizeof text, "projector %.3f px, joint %.3f / %.3f px, %zu points",
                  pv->projector_rms_px, pv->joint_camera_rms_px, pv->joint_projector_rms_px,
                  pv->dense_points);
    lines.emplace_back(text);
  }
  const double font = 0.5 * thick;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const cv::Point at(10, static_cast<int>(24 * thick * (k + 1)));
    cv::putText(img, lines[k], at, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0), 3 * thick,
                cv::LINE_AA);
    cv::putText(img, lines[k], at, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(255, 255, 255), thick,
                cv::LINE_AA);
  }
  return img;
}

// A file name for a view: its folder name with anything but letters, digits, '-', '_' and '.'
// replaced.
std::string reportName(const std::string& view) {
  std::string name;
  for (const char c : view)
    name +=
        (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.') ? c : '_';
  return (name.empty() ? std::string("view") : name) + ".png";
}

int runCalibrate(int argc, char** argv) {
  cli::ArgParser args(argv[0],
                      "Calibrates a camera and a projector from structured-light captures of a "
                      "board, one folder per board pose (at least 3, tilted differently). The "
                      "board is found in each folder's white frame; the projector is calibrated "
                      "from the decoded codes on the board, then both devices and their pose are "
                      "refined together. Writes OpenCV FileStorage YAML (docs/calibration.md).");
  std::string first_dir, board_text, out_text;
  std::optional<std::string> report;
  cli::CodeArgs code_args;
  vision::DecodeOptions options;
  int sample = 8;
  args.option("--captures", "DIR", "capture folder of the first pose; more folders may follow",
              first_dir, cli::required())
      .positional("DIR", "capture folders of further poses")
      .option("--board", "SPEC", "board: chess|circles|acircles:COLSxROWS:MM, e.g. chess:9x7:75",
              board_text, cli::required());
  cli::declareDecodeOptions(args, code_args, options);
  args.option("--sample", "N", "use every Nth camera pixel on the board", sample, cli::whole(1, 64),
              cli::byDefault("8"))
      .option("--report", "DIR", "also write one PNG per view: coverage and corner residuals",
              report)
      .option("--out", "FILE", "calibration file to write (YAML)", out_text, cli::required());
  if (auto rc = args.parse(argc, argv)) return *rc;
  auto fail = [&](int code, const std::string& msg) {
    procam::cli::printError(argv[0], msg);
    return code;
  };
  const sched::MonotonicClock clock;
  const sched::TimePoint start = clock.now();

  auto code = cli::codeFromArgs(code_args);
  if (!code) return fail(cli::kExitBadInput, code.error());
  if (!code->spec.axis(vision::Axis::kCols).present ||
      !code->spec.axis(vision::Axis::kRows).present)
    return fail(cli::kExitBadInput, "calibration needs a code with both columns and rows");
  auto board = vision::parseBoardSpec(board_text);
  if (!board) return fail(cli::kExitBadInput, board.error());
  const fs::path out = out_text;
  const fs::path summary_path = cli::summaryBeside(out, "calibrate");
  std::error_code ec;
  if (!out.parent_path().empty() && !fs::is_directory(out.parent_path(), ec))
    return fail(cli::kExitBadInput, out.parent_path().string() + ": no such folder for --out");
  const std::optional<fs::path> report_dir =
      report ? std::optional<fs::path>(*report) : std::nullopt;
  if (report_dir && !report_dir->parent_path().empty() &&
      !fs::is_directory(report_dir->parent_path(), ec))
    return fail(cli::kExitBadInput,
                report_dir->parent_path().string() + ": no such folder for --report");
  std::size_t white = code->frames.size();
  for (std::size_t i = 0; i < code->frames.size(); ++i)
    if (code->frames[i].role == vision::FrameRole::kWhite) white = i;
  if (white == code->frames.size())
    return fail(cli::kExitBadInput,
                "the layout has no white frame: the board is found in the white frame");

  std::vector<fs::path> dirs = {first_dir};
  for (const auto& p : args.positionals()) dirs.emplace_back(p);
  {
    std::vector<cli::PathArg> inputs = {{"--layout", code_args.layout}};
    for (const auto& d : dirs)
      if (auto listed = vision::listImages(d)) addInputs(inputs, "--captures", *listed);
    if (auto clash = cli::overlappingPaths({{"--out", out}, {"--out", summary_path}}, inputs))
      return fail(cli::kExitBadInput, *clash);
    // OpenCV's FileStorage picks the syntax from the extension.
    if (auto wrong = cli::wrongExtension({"--out", out}, {".yml", ".yaml", ".xml", ".json"},
                                         "an OpenCV FileStorage calibration"))
      return fail(cli::kExitBadInput, *wrong);
  }
  std::vector<vision::BoardDetection> detections;
  std::vector<vision::DecodedView> decoded;
  std::vector<cv::Mat> whites;  // for --report
  std::vector<double> valid_fractions;
  cv::Size size;
  for (std::size_t d = 0; d < dirs.size(); ++d) {
    progressBar("decoding", d, dirs.size());
    // Folder names are what tells poses apart; the path prefix is usually shared.
    const std::string name =
        dirs[d].filename().empty() ? dirs[d].string() : dirs[d].filename().string();
    auto files = vision::listImages(dirs[d]);
    if (!files) return fail(cli::kExitBadInput, files.error());
    if (files->size() != code->frames.size())
      return fail(cli::kExitBadInput, dirs[d].string() + ": " + std::to_string(files->size()) +
                                          " images, expected " +
                                          std::to_string(code->frames.size()) + " for layout '" +
                                          code_args.layout + "'");
    auto captures = vision::readCaptures(*files);
    if (!captures) return fail(cli::kExitBadInput, captures.error());
    if (d == 0) size = captures->front().size();
    if (captures->front().size() != size)
      return fail(cli::kExitBadInput,
                  name + ": images are " + std::to_string(captures->front().cols) + "x" +
                      std::to_string(captures->front().rows) + ", the first folder's are " +
                      std::to_string(size.width) + "x" + std::to_string(size.height));
    auto maps = vision::decode(code->spec, code->frames, *captures, options);
    if (!maps) return fail(cli::kExitBadInput, dirs[d].string() + ": " + maps.error());
    cv::Mat grey = (*captures)[white];
    if (grey.depth() != CV_8U) grey.convertTo(grey, CV_8U, 1.0 / 257);
    detections.push_back(vision::detectBoard(*board, grey, name));
    decoded.push_back({name, maps->col, maps->row});
    valid_fractions.push_back(maps->validFraction());
    if (report_dir) whites.push_back(grey);
  }
  progressBar("decoding", dirs.size(), dirs.size());

  auto camera = vision::calibrateCamera(*board, detections, size);
  if (!camera) return fail(cli::kExitFailure, camera.error() + "\nnothing written");
  vision::ProjectorCalibrationOptions popt;
  popt.sample_stride = sample;
  auto rig = vision::calibrateProCam(*board, *camera, decoded, code->spec.projectorSize(), popt);
  if (!rig) return fail(cli::kExitFailure, rig.error() + "\nnothing written");

  std::printf("%-40s %10s %12s %12s %12s   (RMS, pixels)\n", "view", "camera", "projector",
              "joint cam", "joint proj");
  for (const auto& v : camera->views) {
    if (!v.used) {
      std::printf("%-40s left out: %s\n", v.name.c_str(), v.reason.c_str());
      continue;
    }
    const vision::ProCamViewReport* r = nullptr;
    for (const auto& pv : rig->views)
      if (pv.name == v.name) r = &pv;
    if (r)
      std::printf("%-40s %10.4f %12.4f %12.4f %12.4f  (%zu points)\n", v.name.c_str(), v.rms_px,
                  r->projector_rms_px, r->joint_camera_rms_px, r->joint_projector_rms_px,
                  r->dense_points);
    else
      std::printf("%-40s %10.4f  (too few decoded points for the projector)\n", v.name.c_str(),
                  v.rms_px);
  }
  const auto& R = rig->rig;
  std::printf(
      "total RMS: camera %.4f px, projector %.4f px; joint %.4f px (camera %.4f, "
      "projector %.4f, %d iterations)\n",
      R.camera_rms_px, R.projector_rms_px, R.joint_rms_px, rig->joint_camera_rms_px,
      rig->joint_projector_rms_px, rig->joint_iterations);
  std::printf("camera    fx %.2f fy %.2f cx %.2f cy %.2f\n", R.camera.fx(), R.camera.fy(),
              R.camera.cx(), R.camera.cy());
  std::printf("projector fx %.2f fy %.2f cx %.2f cy %.2f\n", R.projector.fx(), R.projector.fy(),
              R.projector.cx(), R.projector.cy());
  std::printf("projector centre in the camera frame: (%.1f, %.1f, %.1f) mm\n",
              R.cam_to_proj.centreOfTarget()[0], R.cam_to_proj.centreOfTarget()[1],
              R.cam_to_proj.centreOfTarget()[2]);
  // The calibration and its view reports together or not at all.
  vision::OutputSet outputs;
  std::size_t report_count = 0;
  if (report_dir) {
    std::vector<vision::OutputImage> images;
    for (std::size_t v = 0; v < camera->views.size(); ++v) {
      const vision::CalibrationView& view = camera->views[v];
      if (!view.used) continue;
      const vision::ProCamViewReport* pv = nullptr;
      for (const auto& r : rig->views)
        if (r.name == view.name) pv = &r;
      images.push_back({reportName(view.name),
                        viewReport(*board, *camera, view, pv, whites[v], decoded[v]), ""});
    }
    if (auto w = vision::stageOutputs(*report_dir, images, outputs); !w)
      return fail(cli::kExitFailure, w.error() + "; nothing written");
    report_count = images.size();
  }
  if (auto w = vision::writeRigCalibration(outputs.stage(out), R); !w)
    return fail(cli::kExitFailure, outputs.inTargetsWords(w.error()) + "; nothing written");
  // Every number the run used, beside the calibration (in place with it or not at all).
  cli::RunSummary summary("calibrate");
  summary.add("board", board_text).add("views", static_cast<int>(dirs.size()));
  summary.add("width", size.width).add("height", size.height).add("sample", sample);
  summary.addDecoding(code_args, *code, options);
  for (std::size_t d = 0; d < valid_fractions.size(); ++d)
    summary.add("valid_fraction_" + std::to_string(d), valid_fractions[d]);
  summary.add("camera_rms_px", R.camera_rms_px)
      .add("projector_rms_px", R.projector_rms_px)
      .add("joint_rms_px", R.joint_rms_px)
      .add("joint_iterations", rig->joint_iterations)
      .add("total_s",
           static_cast<double>(sched::toNanos(clock.now()) - sched::toNanos(start)) * 1e-9);
  if (auto w = summary.stage(outputs, summary_path); !w)
    return fail(cli::kExitFailure, w.error() + "; nothing written");
  if (auto w = outputs.commit(); !w) return fail(cli::kExitFailure, w.error());
  if (report_dir)
    std::printf("wrote %zu view reports to %s\n", report_count, report_dir->string().c_str());
  std::printf("decoding: %s\n", cli::decisionWords(options).c_str());
  std::printf("wrote %s and %s in %.1f s\n", out.string().c_str(), summary_path.string().c_str(),
              static_cast<double>(sched::toNanos(clock.now()) - sched::toNanos(start)) * 1e-9);
  return cli::kExitOk;
}

}  // namespace
}  // namespace procam

PROCAM_COMMAND("calibrate", "calibrate a camera and a projector from captures of a board",
               procam::runCalibrate);
