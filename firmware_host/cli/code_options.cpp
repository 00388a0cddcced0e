#include "firmware_host/cli/code_options.hpp"

#include <charconv>
#include <filesystem>

namespace procam::cli {

void declareCodeOptions(ArgParser& args, bool with_axes) {
  args.option("--layout", "PRESET|FILE", "frame order (as for procam decode)", true)
      .option("--proj", "WxH", "projector size in pixels (required unless the layout file has it)")
      .option("--step", "S", "projector pixels per stripe (default 1)")
      .option("--codes", "gray|binary", "code family (default gray)")
      .option("--bits", "N", "bits per axis (default: the fewest that cover it)");
  if (with_axes) args.option("--axes", "cols,rows", "coded axes (default cols,rows)");
}

std::expected<int, std::string> wholeNumber(const ArgParser& args, const std::string& name, int lo,
                                            int hi) {
  const std::string text = args.getOr(name, "");
  int v = 0;
  const auto [end, e] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || e != std::errc() || end != text.data() + text.size() || v < lo || v > hi)
    return std::unexpected(name + " '" + text + "': expected a whole number from " +
                           std::to_string(lo) + " to " + std::to_string(hi));
  return v;
}

std::expected<CodeOptions, std::string> codeFromArgs(const ArgParser& args) {
  std::string layout = args.getOr("--layout", "");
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
  if (args.has("--proj")) {
    auto size = vision::parseSize("--proj", *args.get("--proj"));
    if (!size) return std::unexpected(size.error());
    params.proj_width = size->width;
    params.proj_height = size->height;
  }
  if (params.proj_width == 0)
    return std::unexpected("missing --proj WxH (the layout is not a sequence file that gives it)");
  if (args.has("--step")) {
    auto step = wholeNumber(args, "--step", 1, 65536);
    if (!step) return std::unexpected(step.error());
    params.step = *step;
  }
  if (args.has("--bits")) {
    auto bits = wholeNumber(args, "--bits", 1, 16);
    if (!bits) return std::unexpected(bits.error());
    params.bits_cols = params.bits_rows = *bits;
  }
  if (args.has("--codes")) {
    auto family = vision::parseFamily("--codes", *args.get("--codes"));
    if (!family) return std::unexpected(family.error());
    params.family = *family;
  }
  if (args.has("--axes")) {
    auto axes = vision::parseAxes("--axes", *args.get("--axes"));
    if (!axes) return std::unexpected(axes.error());
    params.cols = axes->cols;
    params.rows = axes->rows;
  }
  auto spec = vision::CodeSpec::make(params);
  if (!spec) return std::unexpected(spec.error());
  auto frames = vision::parseLayout(layout, *spec);
  if (!frames) return std::unexpected(frames.error());
  return CodeOptions{*spec, *frames};
}

}  // namespace procam::cli
