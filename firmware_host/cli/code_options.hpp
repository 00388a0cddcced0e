#pragma once
// The structured-light code options that `procam calibrate` and `procam scan` share: --layout
// (a preset, an item list or a sequence file), --proj, --step, --codes, --bits and --axes, read the
// way `procam decode` reads them, so the three programs accept the same words.
#include <expected>
#include <string>
#include <vector>

#include "firmware_host/cli/args.hpp"
#include "vision/code_pattern.hpp"
#include "vision/sequence_layout.hpp"

namespace procam::cli {

struct CodeOptions {
  vision::CodeSpec spec;
  std::vector<vision::FrameTag> frames;
};

// Declares the options on `args` (--layout required; --axes only where `with_axes`).
void declareCodeOptions(ArgParser& args, bool with_axes);

// The code and frame order from parsed arguments; the message names the option, the value and
// what was expected.
std::expected<CodeOptions, std::string> codeFromArgs(const ArgParser& args);

// A whole number option within [lo, hi]: "--NAME 'TEXT': expected a whole number from lo to hi".
std::expected<int, std::string> wholeNumber(const ArgParser& args, const std::string& name, int lo,
                                            int hi);

}  // namespace procam::cli
