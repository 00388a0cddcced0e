#pragma once
// Files appear whole or not at all. A file is written under a temporary name beside its target
// (the same folder, so the rename is atomic on one file system) and renamed into place: a write
// that fails leaves the target as it was and no temporary behind. Every writer of procam goes
// through here.
#include <expected>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace procam::vision {

// The temporary name for `path`: hidden, beside it, with the process id (two processes writing
// the same target do not share one), the extension kept last (OpenCV and the PLY writer choose
// the format from it).
std::filesystem::path temporaryPathFor(const std::filesystem::path& path);

// Writes the file through `write`, which is given the temporary path and returns what went
// wrong; then renames it into place. On any failure the temporary is removed.
using FileWriter = std::function<std::expected<void, std::string>(const std::filesystem::path&)>;
std::expected<void, std::string> writeAtomically(const std::filesystem::path& path,
                                                 const FileWriter& write);

// `bytes` as the whole file.
std::expected<void, std::string> writeBytesAtomically(const std::filesystem::path& path,
                                                      std::string_view bytes);

}  // namespace procam::vision
