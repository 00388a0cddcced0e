// Sequence layouts (sequence.yaml, vision/sequence_layout.hpp) as procam decode, calibrate and
// scan take them from --layout: codeFromArgs reads the file (readSequenceFile: FileStorage as for
// calibrations, the frames and the code fields), makes the code spec it gives and parses the
// layout's items against it. It takes a path.
#include <cstddef>
#include <cstdint>

#include "firmware_host/cli/code_options.hpp"
#include "tests/fuzz/fuzz_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  procam::cli::CodeArgs args;
  args.layout = procam::fuzz::writeInput("sequence.yaml", data, size).string();
  (void)procam::cli::codeFromArgs(args);
  return 0;
}
