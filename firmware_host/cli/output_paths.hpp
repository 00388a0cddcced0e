#pragma once
// An output that is one of a command's inputs would destroy what it reads (`procam scan --out`
// on its --calib file overwrote the calibration), and two outputs on one path lose the first:
// both are refused before anything is written. "The same" is the same file by any path (links,
// "..", relative or absolute), for files that exist; outputs that do not exist yet are compared
// by their absolute, normalised paths.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace procam::cli {

struct PathArg {
  std::string option;  // "--out", "--calib", "--images (a_01.png)"
  std::filesystem::path path;
};

// The refusal, "--out 'c.yml': the same file as --calib 'cal/c.yml': expected an output path
// that is none of the inputs", or nullopt when every output is apart from the inputs and from
// the other outputs.
std::optional<std::string> overlappingPaths(const std::vector<PathArg>& outputs,
                                            const std::vector<PathArg>& inputs);

// An output's format follows its extension, and an extension that names another format is
// refused (`--depth d.png` wrote an 8-bit PNG where a float TIFF was asked for): "--depth
// 'd.png': extension '.png', expected .tif or .tiff (a 32-bit float TIFF)", or nullopt when the
// extension (compared without case) is one of `extensions`.
std::optional<std::string> wrongExtension(const PathArg& output,
                                          const std::vector<std::string>& extensions,
                                          const std::string& format);

// Every file `files` lists, as inputs of `option` ("--images DIR" and its captures).
void addInputs(std::vector<PathArg>& inputs, const std::string& option,
               const std::vector<std::filesystem::path>& files);

}  // namespace procam::cli
