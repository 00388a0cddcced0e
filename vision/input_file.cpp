#include "vision/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "vision/input_limits.hpp"

namespace procam::vision {
namespace {

// Closes on every path out of readInputFile.
class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

const char* notRegular(mode_t mode) {
  if (S_ISDIR(mode)) return "is a directory";
  if (S_ISCHR(mode)) return "is a character device, not a regular file";
  if (S_ISBLK(mode)) return "is a block device, not a regular file";
  if (S_ISFIFO(mode)) return "is a pipe, not a regular file";
  if (S_ISSOCK(mode)) return "is a socket, not a regular file";
  return "is not a regular file";
}

}  // namespace

std::uintmax_t maxBytes(InputKind kind) {
  switch (kind) {
    case InputKind::kDescription:
      return kMaxDescriptionBytes;
    case InputKind::kCalibration:
      return kMaxCalibrationBytes;
    case InputKind::kLayout:
      return kMaxLayoutBytes;
    case InputKind::kSmallText:
      return kMaxSmallTextBytes;
    case InputKind::kMesh:
      return kMaxMeshBytes;
    case InputKind::kImage:
      return kMaxImageFileBytes;
  }
  return 0;
}

std::string describe(InputKind kind) {
  const char* what = "a file";
  switch (kind) {
    case InputKind::kDescription:
      what = "a YAML description";
      break;
    case InputKind::kCalibration:
      what = "a calibration file";
      break;
    case InputKind::kLayout:
      what = "a sequence layout file";
      break;
    case InputKind::kSmallText:
      what = "a text file";
      break;
    case InputKind::kMesh:
      what = "a mesh or point cloud file";
      break;
    case InputKind::kImage:
      what = "an image file";
      break;
  }
  return std::string(what) + " of at most " + byteSize(maxBytes(kind));
}

std::string byteSize(std::uintmax_t bytes) {
  if (bytes < kKiB) return std::to_string(bytes) + " bytes";
  const char* unit = "KiB";
  double v = static_cast<double>(bytes) / static_cast<double>(kKiB);
  if (bytes >= kGiB) {
    unit = "GiB";
    v = static_cast<double>(bytes) / static_cast<double>(kGiB);
  } else if (bytes >= kMiB) {
    unit = "MiB";
    v = static_cast<double>(bytes) / static_cast<double>(kMiB);
  }
  char text[48];
  if (v == static_cast<double>(static_cast<std::uintmax_t>(v)))
    std::snprintf(text, sizeof text, "%.0f %s", v, unit);
  else
    std::snprintf(text, sizeof text, "%.1f %s", v, unit);
  return text;
}

std::expected<std::string, std::string> readInputFile(const std::filesystem::path& path,
                                                      InputKind kind, std::string_view expected) {
  const std::string wanted = expected.empty() ? describe(kind) : std::string(expected);
  auto fail = [&](const std::string& why) {
    return std::unexpected(path.string() + ": " + why + ": expected " + wanted);
  };
  const std::uintmax_t limit = maxBytes(kind);
  // Opened before it is looked at, so what is checked is what is read; O_NONBLOCK keeps a pipe
  // from holding the open until a writer comes.
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
  if (fd.get() < 0) return fail("cannot read (" + std::string(std::strerror(errno)) + ")");
  struct stat st {};
  if (::fstat(fd.get(), &st) != 0)
    return fail("cannot read (" + std::string(std::strerror(errno)) + ")");
  if (!S_ISREG(st.st_mode)) return fail(notRegular(st.st_mode));
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  auto tooBig = [&](std::uintmax_t bytes, const char* at_least) {
    return fail(std::string("is ") + at_least + std::to_string(bytes) + " bytes, over the " +
                byteSize(limit) + " bound");
  };
  if (size > limit) return tooBig(size, "");
  std::string text;
  text.resize(static_cast<std::size_t>(size));
  std::size_t have = 0;
  // Read to the end even past the size stat gave (a file that grows, or /proc's zero sizes), one
  // byte beyond the bound at most.
  for (;;) {
    if (have == text.size()) {
      if (text.size() > limit) return tooBig(text.size(), "at least ");
      text.resize(std::min<std::uintmax_t>(limit + 1, std::max<std::size_t>(4096, 2 * have)));
    }
    const ssize_t n = ::read(fd.get(), text.data() + have, text.size() - have);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("cannot read (" + std::string(std::strerror(errno)) + ")");
    }
    if (n == 0) break;
    have += static_cast<std::size_t>(n);
  }
  text.resize(have);
  return text;
}

}  // namespace procam::vision
