#pragma once
// The structured-light decoding options that `procam decode`, `procam calibrate` and `procam scan`
// share: the code (--layout: a preset, an item list or a sequence file; --proj, --step, --codes,
// --axes, --bits, --centred), read and combined with a sequence file the same way, and the bit
// decisions (--subpixel, --decision, --black-threshold, --white-threshold, --relative-margin).
// Declared once here, so a folder that needs a threshold in decode needs the same words in scan.
#include <expected>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/numbers.hpp"
#include "vision/code_pattern.hpp"
#include "vision/decoder.hpp"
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

ValueParser<int> stepParser();  // 1 to 65536
ValueParser<int> bitsParser();  // 1 to 16

struct CodeOptions {
  vision::CodeSpec spec;
  std::vector<vision::FrameTag> frames;
};

// Declares every decoding option on `args`, into `code` and `options` (--layout required; the
// defaults are DecodeOptions' own, which `procam decode --help` shows).
void declareDecodeOptions(ArgParser& args, CodeArgs& code, vision::DecodeOptions& options);

// "decision auto, black threshold 40, white threshold 5, relative margin 0": the thresholds a
// run used, for its printed summary.
std::string decisionWords(const vision::DecodeOptions& options);
const char* decisionName(vision::BitDecision decision);

// The code and frame order; the message names the option, the value and what was expected.
std::expected<CodeOptions, std::string> codeFromArgs(const CodeArgs& given);

}  // namespace procam::cli
