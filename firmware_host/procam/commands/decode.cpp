// procam decode: decodes a folder of structured-light captures into per-pixel projector
// coordinates (col.tiff, row.tiff), a validity mask (mask.png) and a confidence map
// (confidence.tiff), and prints a summary, also written as decode.yml (every number the run used).
// Nothing is written unless everything succeeds.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/choices.hpp"
#include "firmware_host/cli/code_options.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/numbers.hpp"
#include "firmware_host/cli/output_paths.hpp"
#include "firmware_host/cli/pixel_size.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "firmware_host/cli/run_summary.hpp"
#include "sched/monotonic_clock.hpp"
#include "vision/code_pattern.hpp"
#include "vision/decoder.hpp"
#include "vision/map_io.hpp"
#include "vision/sequence_layout.hpp"

namespace procam {
namespace {

namespace fs = std::filesystem;

void progressBar(const char* what, std::size_t done, std::size_t total) {
  if (!isatty(STDERR_FILENO) || total < 8) return;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(kWidth * done / total);
  std::fprintf(stderr, "\r%-10s [%.*s%*s] %zu/%zu", what, filled, "##############################",
               kWidth - filled, "", done, total);
  if (done == total) std::fputc('\n', stderr);
}

double millisSince(const sched::MonotonicClock& clock, sched::TimePoint start) {
  return static_cast<double>(sched::toNanos(clock.now()) - sched::toNanos(start)) * 1e-6;
}

int runDecode(int argc, char** argv) {
  cli::ArgParser args(argv[0],
                      "Decodes a folder of structured-light captures (in layout order, by "
                      "natural file-name order) into col.tiff and row.tiff (32-bit float "
                      "projector pixels at the stripe centre, NaN where invalid), mask.png, "
                      "confidence.tiff and decode.yml (every number the run used).");
  std::string images, out;
  cli::CodeArgs code;
  vision::DecodeOptions options;
  args.option("--images", "DIR", "folder of captures (8- or 16-bit images)", images,
              cli::required());
  cli::declareDecodeOptions(args, code, options);
  args.option("--out", "DIR", "output folder (created if missing)", out, cli::required());
  if (auto rc = args.parse(argc, argv)) return *rc;
  auto fail = [&](const std::string& msg) {
    procam::cli::printError(argv[0], msg);
    return cli::kExitBadInput;
  };
  const sched::MonotonicClock clock;
  const sched::TimePoint start = clock.now();

  // The code: from the sequence file if the layout names one, then the options on top.
  auto decoded_code = cli::codeFromArgs(code);
  if (!decoded_code) return fail(decoded_code.error());
  const vision::CodeSpec* spec = &decoded_code->spec;
  const std::vector<vision::FrameTag>* frames = &decoded_code->frames;

  const fs::path images_dir = images;
  auto files = vision::listImages(images_dir);
  if (!files) return fail(files.error());
  {
    std::vector<cli::PathArg> inputs = {{"--layout", code.layout}};
    addInputs(inputs, "--images", *files);
    std::vector<cli::PathArg> written;
    for (const char* name : {"col.tiff", "row.tiff", "mask.png", "confidence.tiff", "decode.yml"})
      written.push_back({"--out", fs::path(out) / name});
    if (auto clash = cli::overlappingPaths(written, inputs)) return fail(*clash);
  }
  if (files->size() != frames->size())
    return fail(images_dir.string() + ": " + std::to_string(files->size()) + " images, expected " +
                std::to_string(frames->size()) + " for layout '" + code.layout + "'");
  auto captures = vision::readCaptures(
      *files, [](std::size_t d, std::size_t t) { progressBar("reading", d, t); });
  if (!captures) return fail(captures.error());
  const double read_ms = millisSince(clock, start);

  const sched::TimePoint decode_start = clock.now();
  auto maps = vision::decode(*spec, *frames, *captures, options);
  if (!maps) return fail(maps.error());
  const double decode_ms = millisSince(clock, decode_start);

  const cv::Size size = captures->front().size();
  cli::RunSummary summary("decode");
  summary.add("images", images).add("width", size.width).add("height", size.height);
  summary.addDecoding(code, *decoded_code, options);
  summary.add("valid_fraction", maps->validFraction())
      .add("valid_pixels", cv::countNonZero(maps->mask))
      .add("read_ms", read_ms)
      .add("decode_ms", decode_ms)
      .add("total_ms", millisSince(clock, start));
  std::vector<vision::OutputImage> outputs;
  if (!maps->col.empty()) outputs.push_back({"col.tiff", maps->col, {}});
  if (!maps->row.empty()) outputs.push_back({"row.tiff", maps->row, {}});
  outputs.push_back({"mask.png", maps->mask, {}});
  outputs.push_back({"confidence.tiff", maps->confidence, {}});
  // Every number this run used, beside the maps it describes (written with them or not at all).
  outputs.push_back({"decode.yml", {}, summary.yaml()});
  auto written = vision::writeOutputs(out, outputs);
  if (!written) {
    procam::cli::printError(argv[0], written.error());
    return cli::kExitFailure;
  }
  std::printf("decoded %zu captures of %dx%d (%s, %d+%d bits, step %d%s)\n", captures->size(),
              size.width, size.height, vision::familyName(spec->family()),
              spec->axis(vision::Axis::kCols).bits, spec->axis(vision::Axis::kRows).bits,
              spec->params().step, options.subpixel ? ", sub-pixel" : "");
  std::printf("%s\n", cli::decisionWords(options).c_str());
  std::printf("valid: %.2f%% of pixels (%d)\n", 100.0 * maps->validFraction(),
              cv::countNonZero(maps->mask));
  std::printf("time: read %.1f ms, decode %.1f ms, total %.1f ms\n", read_ms, decode_ms,
              millisSince(clock, start));
  std::printf("wrote %zu files to %s\n", outputs.size(), out.c_str());
  return cli::kExitOk;
}

}  // namespace
}  // namespace procam

PROCAM_COMMAND("decode", "decode structured-light captures into projector coordinate maps",
               procam::runDecode);
