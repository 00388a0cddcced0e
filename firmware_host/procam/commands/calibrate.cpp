// procam calibrate: calibrates a camera and a projector together from structured-light captures
// of a calibration board (one folder per board pose), and writes the rig as OpenCV FileStorage
// YAML. The method is in docs/calibration.md; nothing is written unless everything succeeds.
#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "sched/monotonic_clock.hpp"
#include "vision/calib_board.hpp"
#include "vision/calib_camera.hpp"
#include "vision/calib_io.hpp"
#include "vision/calib_projector.hpp"
#include "vision/code_pattern.hpp"
#include "vision/decoder.hpp"
#include "vision/map_io.hpp"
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

struct Code {
  vision::CodeSpec spec;
  std::vector<vision::FrameTag> frames;
};

// The code and frame order from --layout (a preset, an item list or a sequence file), --proj,
// --step, --codes and --bits, as `procam decode` reads them.
std::expected<Code, std::string> codeFromArgs(const cli::ArgParser& args) {
  std::string layout = *args.get("--layout");
  vision::CodeParams params;
  std::error_code ec;
  if (fs::is_regular_file(layout, ec)) {
    auto file = vision::readSequenceFile(layout);
    if (!file) return std::unexpected(file.error());
    layout = file->layout;
    if (file->code) params = *file->code;
  }
  if (args.has("--proj")) {
    auto size = vision::parseSize("--proj", *args.get("--proj"));
    if (!size) return std::unexpected(size.error());
    params.proj_width = size->width;
    params.proj_height = size->height;
  }
  if (params.proj_width == 0)
    return std::unexpected("missing --proj WxH (the layout is not a sequence file that gives it)");
  auto count = [&](const char* name, int lo, int hi) -> std::expected<int, std::string> {
    const std::string text = *args.get(name);
    int v = 0;
    const auto [end, e] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (e != std::errc() || end != text.data() + text.size() || v < lo || v > hi)
      return std::unexpected(std::string(name) + " '" + text + "': expected a whole number from " +
                             std::to_string(lo) + " to " + std::to_string(hi));
    return v;
  };
  if (args.has("--step")) {
    auto step = count("--step", 1, 65536);
    if (!step) return std::unexpected(step.error());
    params.step = *step;
  }
  if (args.has("--bits")) {
    auto bits = count("--bits", 1, 16);
    if (!bits) return std::unexpected(bits.error());
    params.bits_cols = params.bits_rows = *bits;
  }
  if (args.has("--codes")) {
    auto family = vision::parseFamily("--codes", *args.get("--codes"));
    if (!family) return std::unexpected(family.error());
    params.family = *family;
  }
  auto spec = vision::CodeSpec::make(params);
  if (!spec) return std::unexpected(spec.error());
  if (!spec->axis(vision::Axis::kCols).present || !spec->axis(vision::Axis::kRows).present)
    return std::unexpected("calibration needs a code with both columns and rows");
  auto frames = vision::parseLayout(layout, *spec);
  if (!frames) return std::unexpected(frames.error());
  return Code{*spec, *frames};
}

int runCalibrate(int argc, char** argv) {
  cli::ArgParser args(argv[0],
                      "Calibrates a camera and a projector from structured-light captures of a "
                      "board, one folder per board pose (at least 3, tilted differently). The "
                      "board is found in each folder's white frame; the projector is calibrated "
                      "from the decoded codes on the board, then both devices and their pose are "
                      "refined together. Writes OpenCV FileStorage YAML (docs/calibration.md).");
  args.option("--captures", "DIR", "capture folder of the first pose; more folders may follow",
              true)
      .positional("DIR", "capture folders of further poses")
      .option("--layout", "PRESET|FILE", "frame order (as for procam decode)", true)
      .option("--board", "SPEC", "board: chess|circles|acircles:COLSxROWS:MM, e.g. chess:9x7:75",
              true)
      .option("--proj", "WxH", "projector size in pixels (required unless the layout file has it)")
      .option("--step", "S", "projector pixels per stripe (default 1)")
      .option("--codes", "gray|binary", "code family (default gray)")
      .option("--bits", "N", "bits per axis (default: the fewest that cover it)")
      .flag("--subpixel", "decode with sub-pixel refinement (more accurate projector)")
      .option("--sample", "N", "use every Nth camera pixel on the board", false, "8")
      .option("--out", "FILE", "calibration file to write (YAML)", true);
  if (auto rc = args.parse(argc, argv)) return *rc;
  auto fail = [&](int code, const std::string& msg) {
    std::fprintf(stderr, "%s: %s\n", argv[0], msg.c_str());
    return code;
  };
  const sched::MonotonicClock clock;
  const sched::TimePoint start = clock.now();

  auto code = codeFromArgs(args);
  if (!code) return fail(cli::kExitBadInput, code.error());
  auto board = vision::parseBoardSpec(*args.get("--board"));
  if (!board) return fail(cli::kExitBadInput, board.error());
  int sample = 0;
  {
    const std::string s = *args.get("--sample");
    const auto [end, e] = std::from_chars(s.data(), s.data() + s.size(), sample);
    if (e != std::errc() || end != s.data() + s.size() || sample < 1 || sample > 64)
      return fail(cli::kExitBadInput, "--sample '" + s + "': expected a whole number 1..64");
  }
  const fs::path out = *args.get("--out");
  std::error_code ec;
  if (!out.parent_path().empty() && !fs::is_directory(out.parent_path(), ec))
    return fail(cli::kExitBadInput, out.parent_path().string() + ": no such folder for --out");
  std::size_t white = code->frames.size();
  for (std::size_t i = 0; i < code->frames.size(); ++i)
    if (code->frames[i].role == vision::FrameRole::kWhite) white = i;
  if (white == code->frames.size())
    return fail(cli::kExitBadInput,
                "the layout has no white frame: the board is found in the white frame");

  std::vector<fs::path> dirs = {*args.get("--captures")};
  for (const auto& p : args.positionals()) dirs.emplace_back(p);
  vision::DecodeOptions options;
  options.subpixel = args.has("--subpixel");
  std::vector<vision::BoardDetection> detections;
  std::vector<vision::DecodedView> decoded;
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
                                          *args.get("--layout") + "'");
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
  if (auto w = vision::writeRigCalibration(out, R); !w) return fail(cli::kExitFailure, w.error());
  std::printf("wrote %s in %.1f s\n", out.string().c_str(),
              static_cast<double>(sched::toNanos(clock.now()) - sched::toNanos(start)) * 1e-9);
  return cli::kExitOk;
}

}  // namespace
}  // namespace procam

PROCAM_COMMAND("calibrate", "calibrate a camera and a projector from captures of a board",
               procam::runCalibrate);
