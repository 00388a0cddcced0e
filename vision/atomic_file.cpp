#include "vision/atomic_file.hpp"

#include <unistd.h>

#include <fstream>

namespace procam::vision {

std::filesystem::path temporaryPathFor(const std::filesystem::path& path) {
  // Built by appending: GCC 12 at -O3 reports a false -Wrestrict on "." + std::string (GCC bug
  // 105329).
  std::string name = ".";
  name += path.stem().string();
  name += ".partial-";
  name += std::to_string(static_cast<long>(::getpid()));
  name += path.extension().string();
  return path.parent_path() / name;
}

std::expected<void, std::string> writeAtomically(const std::filesystem::path& path,
                                                 const FileWriter& write) {
  const std::filesystem::path tmp = temporaryPathFor(path);
  std::error_code ec;
  if (auto written = write(tmp); !written) {
    std::filesystem::remove(tmp, ec);
    return written;
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    return std::unexpected(path.string() + ": cannot rename the finished file into place (" +
                           ec.message() + ")");
  }
  return {};
}

std::expected<void, std::string> writeBytesAtomically(const std::filesystem::path& path,
                                                      std::string_view bytes) {
  return writeAtomically(
      path, [&](const std::filesystem::path& tmp) -> std::expected<void, std::string> {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) return std::unexpected(path.string() + ": cannot create " + tmp.string());
        out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
        out.close();
        if (!out) return std::unexpected(path.string() + ": write failed (disk full?)");
        return {};
      });
}

}  // namespace procam::vision
