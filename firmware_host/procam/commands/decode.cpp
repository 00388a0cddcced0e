// procam decode: decodes a folder of structured-light captures into per-pixel projector
// coordinates (col.tiff, row.tiff), a validity mask (mask.png) and a confidence map
// (confidence.tiff), and prints a summary. Nothing is written unless everything succeeds.
#include <unistd.h>

#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "sched/monotonic_clock.hpp"
#include "vision/code_pattern.hpp"
#include "vision/decoder.hpp"
#include "vision/map_io.hpp"
#include "vision/sequence_layout.hpp"

namespace procam {
namespace {

namespace fs = std::filesystem;

std::expected<int, std::string> parseCount(const std::string& field, const std::string& text,
                                           int lo, int hi) {
  int v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || v < lo || v > hi)
    return std::unexpected(field + " '" + text + "': expected a whole number from " +
                           std::to_string(lo) + " to " + std::to_string(hi));
  return v;
}

std::expected<double, std::string> parseLevel(const std::string& field, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v >= 0.0) || v > 65535.0)
    return std::unexpected(field + " '" + text + "': expected a number from 0 to 65535");
  return v;
}

std::expected<vision::BitDecision, std::string> parseDecision(const std::string& text) {
  if (text == "auto") return vision::BitDecision::kAuto;
  if (text == "complement") return vision::BitDecision::kComplement;
  if (text == "threshold") return vision::BitDecision::kThreshold;
  if (text == "both") return vision::BitDecision::kBoth;
  return std::unexpected("--decision '" + text + "': expected auto, complement, threshold or both");
}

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
                      "projector pixels at the stripe centre, NaN where invalid), mask.png and "
                      "confidence.tiff.");
  args.option("--images", "DIR", "folder of captures (8- or 16-bit images)", true)
      .option("--layout", "PRESET|FILE",
              "frame order: a preset, an item list, or a sequence file (sequence.yaml written "
              "by procam patterns, which also gives the code)",
              true)
      .option("--proj", "WxH", "projector size in pixels (required unless the layout file has it)")
      .option("--step", "S", "projector pixels per stripe (default 1)")
      .option("--codes", "gray|binary", "code family (default gray)")
      .option("--axes", "cols,rows", "coded axes (default cols,rows)")
      .option("--bits", "N", "bits per axis (default: the fewest that cover it)")
      .flag("--centred", "the code is centred on the projector")
      .flag("--subpixel", "refine coordinates within the stripe (docs/decoding.md)")
      .option("--decision", "MODE", "bit decisions: auto, complement, threshold or both", false,
              "auto")
      .option("--black-threshold", "L", "shadow: white - black must exceed L levels", false, "40")
      .option("--white-threshold", "L", "every bit's margin must reach L levels", false, "5")
      .option("--relative-margin", "F", "and F times white - black", false, "0")
      .option("--out", "DIR", "output folder (created if missing)", true);
  if (auto rc = args.parse(argc, argv)) return *rc;
  auto fail = [&](const std::string& msg) {
    std::fprintf(stderr, "%s: %s\n", argv[0], msg.c_str());
    return cli::kExitBadInput;
  };
  const sched::MonotonicClock clock;
  const sched::TimePoint start = clock.now();

  // The code: from the sequence file if the layout names one, then the options on top.
  std::string layout = *args.get("--layout");
  vision::CodeParams params;
  std::error_code ec;
  if (fs::is_regular_file(layout, ec)) {
    auto file = vision::readSequenceFile(layout);
    if (!file) return fail(file.error());
    layout = file->layout;
    if (file->code) params = *file->code;
  }
  if (args.has("--proj")) {
    auto size = vision::parseSize("--proj", *args.get("--proj"));
    if (!size) return fail(size.error());
    params.proj_width = size->width;
    params.proj_height = size->height;
  }
  if (params.proj_width == 0)
    return fail("missing --proj WxH (the layout is not a sequence file that gives it)");
  if (args.has("--step")) {
    auto step = parseCount("--step", *args.get("--step"), 1, 65536);
    if (!step) return fail(step.error());
    params.step = *step;
  }
  if (args.has("--codes")) {
    auto family = vision::parseFamily("--codes", *args.get("--codes"));
    if (!family) return fail(family.error());
    params.family = *family;
  }
  if (args.has("--axes")) {
    auto axes = vision::parseAxes("--axes", *args.get("--axes"));
    if (!axes) return fail(axes.error());
    params.cols = axes->cols;
    params.rows = axes->rows;
  }
  if (args.has("--bits")) {
    auto bits = parseCount("--bits", *args.get("--bits"), 1, 16);
    if (!bits) return fail(bits.error());
    params.bits_cols = params.bits_rows = *bits;
  }
  if (args.has("--centred")) params.centred = true;
  auto spec = vision::CodeSpec::make(params);
  if (!spec) return fail(spec.error());
  auto frames = vision::parseLayout(layout, *spec);
  if (!frames) return fail(frames.error());

  vision::DecodeOptions options;
  auto decision = parseDecision(*args.get("--decision"));
  if (!decision) return fail(decision.error());
  options.decision = *decision;
  auto black = parseLevel("--black-threshold", *args.get("--black-threshold"));
  if (!black) return fail(black.error());
  auto white = parseLevel("--white-threshold", *args.get("--white-threshold"));
  if (!white) return fail(white.error());
  auto relative = parseLevel("--relative-margin", *args.get("--relative-margin"));
  if (!relative || *relative > 1.0) return fail("--relative-margin: expected a number from 0 to 1");
  options.shadow_threshold = *black;
  options.min_margin = *white;
  options.min_relative_margin = *relative;
  options.subpixel = args.has("--subpixel");

  const fs::path images_dir = *args.get("--images");
  auto files = vision::listImages(images_dir);
  if (!files) return fail(files.error());
  if (files->size() != frames->size())
    return fail(images_dir.string() + ": " + std::to_string(files->size()) + " images, expected " +
                std::to_string(frames->size()) + " for layout '" + *args.get("--layout") + "'");
  auto captures = vision::readCaptures(
      *files, [](std::size_t d, std::size_t t) { progressBar("reading", d, t); });
  if (!captures) return fail(captures.error());
  const double read_ms = millisSince(clock, start);

  const sched::TimePoint decode_start = clock.now();
  auto maps = vision::decode(*spec, *frames, *captures, options);
  if (!maps) return fail(maps.error());
  const double decode_ms = millisSince(clock, decode_start);

  std::vector<vision::OutputImage> outputs;
  if (!maps->col.empty()) outputs.push_back({"col.tiff", maps->col, {}});
  if (!maps->row.empty()) outputs.push_back({"row.tiff", maps->row, {}});
  outputs.push_back({"mask.png", maps->mask, {}});
  outputs.push_back({"confidence.tiff", maps->confidence, {}});
  auto written = vision::writeOutputs(*args.get("--out"), outputs);
  if (!written) {
    std::fprintf(stderr, "%s: %s\n", argv[0], written.error().c_str());
    return cli::kExitFailure;
  }
  const cv::Size size = captures->front().size();
  std::printf("decoded %zu captures of %dx%d (%s, %d+%d bits, step %d%s)\n", captures->size(),
              size.width, size.height, vision::familyName(params.family),
              spec->axis(vision::Axis::kCols).bits, spec->axis(vision::Axis::kRows).bits,
              params.step, options.subpixel ? ", sub-pixel" : "");
  std::printf("valid: %.2f%% of pixels (%d)\n", 100.0 * maps->validFraction(),
              cv::countNonZero(maps->mask));
  std::printf("time: read %.1f ms, decode %.1f ms, total %.1f ms\n", read_ms, decode_ms,
              millisSince(clock, start));
  std::printf("wrote %zu files to %s\n", outputs.size(), args.get("--out")->c_str());
  return cli::kExitOk;
}

}  // namespace
}  // namespace procam

PROCAM_COMMAND("decode", "decode structured-light captures into projector coordinate maps",
               procam::runDecode);
