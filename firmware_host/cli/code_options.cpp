#include "firmware_host/cli/code_options.hpp"

#include <filesystem>

#include "firmware_host/cli/pixel_size.hpp"

namespace procam::cli {

ValueParser<int> stepParser() {
  return whole(1, 65536);
}

ValueParser<int> bitsParser() {
  return whole(1, 16);
}

void declareCodeOptions(ArgParser& args, CodeArgs& into, bool with_axes) {
  args.option("--layout", "PRESET|FILE", "frame order (as for procam decode)", into.layout,
              required())
      .option("--proj", "WxH", "projector size in pixels (required unless the layout file has it)",
              into.proj, pixelSize())
      .option("--step", "S", "projector pixels per stripe (default 1)", into.step, stepParser())
      .option("--codes", "gray|binary", "code family (default gray)", into.family,
              vision::parseFamily)
      .option("--bits", "N", "bits per axis (default: the fewest that cover it)", into.bits,
              bitsParser());
  if (with_axes)
    args.option("--axes", "cols,rows", "coded axes (default cols,rows)", into.axes,
                vision::parseAxes);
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
