#include "firmware_host/cli/code_options.hpp"

#include <cstdio>
#include <filesystem>

#include "firmware_host/cli/choices.hpp"
#include "firmware_host/cli/pixel_size.hpp"

namespace procam::cli {

ValueParser<int> stepParser() {
  return whole(1, 65536);
}

ValueParser<int> bitsParser() {
  return whole(1, 16);
}

void declareDecodeOptions(ArgParser& args, CodeArgs& code, vision::DecodeOptions& options) {
  const auto level = decimal(0, 65535, "a number from 0 to 65535");
  args.option("--layout", "PRESET|FILE",
              "frame order: a preset, an item list, or a sequence file (sequence.yaml written "
              "by procam patterns, which also gives the code)",
              code.layout, required())
      .option("--proj", "WxH", "projector size in pixels (required unless the layout file has it)",
              code.proj, pixelSize())
      .option("--step", "S", "projector pixels per stripe (default 1)", code.step, stepParser())
      .option("--codes", "gray|binary", "code family (default gray)", code.family,
              vision::parseFamily)
      .option("--axes", "cols,rows", "coded axes (default cols,rows)", code.axes, vision::parseAxes)
      .option("--bits", "N", "bits per axis (default: the fewest that cover it)", code.bits,
              bitsParser())
      .flag("--centred", "the code is centred on the projector", code.centred)
      .flag("--subpixel", "refine coordinates within the stripe (docs/decoding.md)",
            options.subpixel)
      .option("--decision", "MODE", "bit decisions: auto, complement, threshold or both",
              options.decision,
              oneOf<vision::BitDecision>({{"auto", vision::BitDecision::kAuto},
                                          {"complement", vision::BitDecision::kComplement},
                                          {"threshold", vision::BitDecision::kThreshold},
                                          {"both", vision::BitDecision::kBoth}}),
              byDefault("auto"))
      .option("--black-threshold", "L", "shadow: white - black must exceed L levels",
              options.shadow_threshold, level, byDefault("40"))
      .option("--white-threshold", "L", "every bit's margin must reach L levels",
              options.min_margin, level, byDefault("5"))
      .option("--relative-margin", "F", "and F times white - black", options.min_relative_margin,
              decimal(0, 1, "a number from 0 to 1"), byDefault("0"));
}

const char* decisionName(vision::BitDecision decision) {
  switch (decision) {
    case vision::BitDecision::kAuto:
      return "auto";
    case vision::BitDecision::kComplement:
      return "complement";
    case vision::BitDecision::kThreshold:
      return "threshold";
    case vision::BitDecision::kBoth:
      return "both";
  }
  return "?";
}

std::string decisionWords(const vision::DecodeOptions& options) {
  char text[160];
  std::snprintf(text, sizeof text,
                "decision %s, black threshold %g, white threshold %g, relative margin %g%s",
                decisionName(options.decision), options.shadow_threshold, options.min_margin,
                options.min_relative_margin, options.subpixel ? ", sub-pixel" : "");
  return text;
}

std::expected<CodeOptions, std::string> codeFromArgs(const CodeArgs& given) {
  std::string layout = given.layout;
  vision::CodeParams params;
  std::error_code ec;
  // A sequence file (as `procam patterns` writes) carries the layout and usually the code; the
  // options given on the command line override what it says.
  if (std::filesystem::is_regular_file(layout, ec)) {
    auto file = vision::readSequenceFile(layout);
    if (!file) return std::unexpected(file.error());
    layout = file->layout;
    if (file->code) params = *file->code;
  }
  if (given.proj) {
    params.proj_width = given.proj->width;
    params.proj_height = given.proj->height;
  }
  if (params.proj_width == 0)
    return std::unexpected("missing --proj WxH (the layout is not a sequence file that gives it)");
  if (given.step) params.step = *given.step;
  if (given.bits) params.bits_cols = params.bits_rows = *given.bits;
  if (given.family) params.family = *given.family;
  if (given.axes) {
    params.cols = given.axes->cols;
    params.rows = given.axes->rows;
  }
  if (given.centred) params.centred = true;
  auto spec = vision::CodeSpec::make(params);
  if (!spec) return std::unexpected(spec.error());
  auto frames = vision::parseLayout(layout, *spec);
  if (!frames) return std::unexpected(frames.error());
  return CodeOptions{*spec, *frames};
}

}  // namespace procam::cli
