// procam patterns: writes a structured-light sequence as 8-bit PNG images (one per frame, in
// layout order) and sequence.yaml describing it, for a projector or another tool to show.
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/code_options.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/pixel_size.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "vision/code_pattern.hpp"
#include "vision/map_io.hpp"
#include "vision/sequence_layout.hpp"

namespace procam {
namespace {

std::string presetHelp() {
  std::string s = "frame order: a preset (";
  bool first = true;
  for (const auto& p : vision::layoutPresets()) {
    s += (first ? "" : ", ") + std::string(p.name);
    first = false;
  }
  return s + ") or items, see docs/decoding.md";
}

void progressBar(const char* what, std::size_t done, std::size_t total) {
  if (!isatty(STDERR_FILENO) || total < 8) return;
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(kWidth * done / total);
  std::fprintf(stderr, "\r%-10s [%.*s%*s] %zu/%zu", what, filled, "##############################",
               kWidth - filled, "", done, total);
  if (done == total) std::fputc('\n', stderr);
}

int runPatterns(int argc, char** argv) {
  cli::ArgParser args(argv[0],
                      "Writes a structured-light code sequence as 8-bit PNG images "
                      "(pattern_00.png, ... in layout order) and sequence.yaml describing it.");
  cv::Size size;
  vision::CodeFamily family{};
  vision::AxesChoice axes;
  int step = 1, bits = 0;
  bool centred = false, no_complement = false;
  std::string layout, out;
  args.option("--proj", "WxH", "projector size in pixels", size, cli::pixelSize(), cli::required())
      .option("--codes", "gray|binary", "code family", family, vision::parseFamily,
              cli::byDefault("gray"))
      .option("--axes", "cols,rows", "coded axes: cols, rows or cols,rows", axes, vision::parseAxes,
              cli::byDefault("cols,rows"))
      .option("--step", "S", "projector pixels per stripe", step, cli::stepParser(),
              cli::byDefault("1"))
      .option("--bits", "N", "bits per axis, 1 to 16 (default: the fewest that cover it)", bits,
              cli::bitsParser())
      .flag("--centred", "centre the code on the projector", centred)
      .flag("--no-complement", "leave out the complement frames", no_complement)
      .option("--layout", "PRESET|ITEMS", presetHelp(), layout, cli::byDefault("opencv"))
      .option("--out", "DIR", "output folder (created if missing)", out, cli::required());
  if (auto rc = args.parse(argc, argv)) return *rc;
  auto fail = [&](const std::string& msg) {
    procam::cli::printError(argv[0], msg);
    return cli::kExitBadInput;
  };
  vision::CodeParams params{
      size.width,           size.height,          family, axes.cols, axes.rows, step,
      axes.cols ? bits : 0, axes.rows ? bits : 0, centred};
  auto spec = vision::CodeSpec::make(params);
  if (!spec) return fail(spec.error());
  if (no_complement) layout = vision::withoutComplements(layout);
  auto frames = vision::parseLayout(layout, *spec);
  if (!frames) return fail(frames.error());

  const auto images = vision::renderSequence(*spec, *frames);
  const int digits = images.size() > 100 ? 3 : 2;
  std::vector<vision::OutputImage> outputs;
  for (std::size_t i = 0; i < images.size(); ++i) {
    char name[48];
    std::snprintf(name, sizeof name, "pattern_%0*zu.png", digits, i);
    outputs.push_back({name, images[i], {}});
  }
  outputs.push_back({"sequence.yaml", {}, vision::sequenceFileText(*spec, layout)});
  auto written = vision::writeOutputs(
      out, outputs, [](std::size_t d, std::size_t t) { progressBar("encoding", d, t); });
  if (!written) {
    procam::cli::printError(argv[0], written.error());
    return cli::kExitFailure;
  }
  std::printf("wrote %zu frames (%dx%d, %s, %d+%d bits, step %d) and sequence.yaml to %s\n",
              images.size(), size.width, size.height, vision::familyName(family),
              spec->axis(vision::Axis::kCols).bits, spec->axis(vision::Axis::kRows).bits, step,
              out.c_str());
  return cli::kExitOk;
}

}  // namespace
}  // namespace procam

PROCAM_COMMAND("patterns", "write structured-light code patterns as PNG images",
               procam::runPatterns);
