#pragma once
// The one way procam reads a file it is given: the path must name a regular file (a folder, a
// device such as /dev/zero, a pipe or a socket is refused before any byte is read), its size must
// be within the bound of its kind (input_limits.hpp), and no more than that bound is ever read,
// whatever the file system says its size is. Messages are "PATH: what is wrong: expected
// <what the reader wanted>".
#include <cstdint>
#include <expected>
#include <filesystem>
#include <string>
#include <string_view>

namespace procam::vision {

enum class InputKind {
  kDescription,  // unit and installation YAML
  kCalibration,  // calibration files, every layout
  kLayout,       // sequence layouts
  kSmallText,    // tracker paths, cost profiles, latency histograms, material libraries
  kMesh,         // PLY, OBJ, glTF and their buffers
  kImage,        // captures, maps, textures
};

// The bound of a kind and the words for it ("a calibration file of at most 4 MiB").
std::uintmax_t maxBytes(InputKind kind);
std::string describe(InputKind kind);

// The whole file. `expected` replaces describe(kind) in the messages when the caller has its own
// words for what it wanted.
std::expected<std::string, std::string> readInputFile(const std::filesystem::path& path,
                                                      InputKind kind,
                                                      std::string_view expected = {});

// Sizes in people's units: "4 MiB", "1.5 GiB", "812 bytes".
std::string byteSize(std::uintmax_t bytes);

}  // namespace procam::vision
