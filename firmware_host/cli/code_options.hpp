#pragma once
// The structured-light code options that `procam decode`, `procam calibrate` and `procam scan`
// share: --layout (a preset, an item list or a sequence file), --proj, --step, --codes, --bits,
// --axes (and decode's --centred), read and combined with a sequence file the same way, so the
// three programs accept the same words.
#include <expected>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/numbers.hpp"
#include "vision/code_pattern.hpp"
#include "vision/sequence_layout.hpp"

namespace procam::cli {

// The code options as given; what is not given comes from the sequence file or the defaults.
struct CodeArgs {
  std::string layout;
  std::optional<cv::Size> proj;
  std::optional<int> step, bits;
  std::optional<vision::CodeFamily> family;
  std::optional<vision::AxesChoice> axes;
  bool centred = false;
};

// The parsers of --step and --bits, for decode, which declares the options with its own help.
ValueParser<int> stepParser();  // 1 to 65536
ValueParser<int> bitsParser();  // 1 to 16

struct CodeOptions {
  vision::CodeSpec spec;
  std::vector<vision::FrameTag> frames;
};

// Declares the options on `args` into `into` (--layout required; --axes only where `with_axes`).
void declareCodeOptions(ArgParser& args, CodeArgs& into, bool with_axes);

// The code and frame order; the message names the option, the value and what was expected.
std::expected<CodeOptions, std::string> codeFromArgs(const CodeArgs& given);

}  // namespace procam::cli
