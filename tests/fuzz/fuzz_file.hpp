#pragma once
// For the readers that take a path (they open and bound the file themselves, and some choose the
// parser by the name's extension): the fuzzer's bytes written to one file, in a folder of this
// process's own, replaced on every input.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace procam::fuzz {

inline const std::filesystem::path& fuzzDir() {
  static const std::filesystem::path dir = [] {
    std::string t = (std::filesystem::temp_directory_path() / "procam_fuzz.XXXXXX").string();
    if (!mkdtemp(t.data())) std::abort();
    // Removed at a normal exit (the end of a run); a crash leaves it, with the input in it.
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(fuzzDir(), ignored);
    });
    return std::filesystem::path(t);
  }();
  return dir;
}

// `name` is the file's name in that folder ("input.ply").
inline std::filesystem::path writeInput(const std::string& name, const std::uint8_t* data,
                                        std::size_t size) {
  const std::filesystem::path p = fuzzDir() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) std::abort();
  return p;
}

}  // namespace procam::fuzz
