#include "firmware_host/cli/output_paths.hpp"

#include <cctype>
#include <system_error>

namespace procam::cli {
namespace {

namespace fs = std::filesystem;

bool sameFile(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec) && !ec;
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ec), ec);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return !ec && ca == cb;
}

std::string quoted(const PathArg& p) {
  return p.option + " '" + p.path.string() + "'";
}

}  // namespace

std::optional<std::string> overlappingPaths(const std::vector<PathArg>& outputs,
                                            const std::vector<PathArg>& inputs) {
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    std::error_code ec;
    // An output that does not exist yet is no input's file.
    if (fs::exists(outputs[o].path, ec))
      for (const PathArg& in : inputs)
        if (sameFile(outputs[o].path, in.path))
          return quoted(outputs[o]) + ": the same file as " + quoted(in) +
                 ": expected an output path that is none of the inputs";
    for (std::size_t e = 0; e < o; ++e)
      if (sameFile(outputs[o].path, outputs[e].path))
        return quoted(outputs[o]) + ": the same file as " + quoted(outputs[e]) +
               ": expected each output its own path";
  }
  return std::nullopt;
}

std::optional<std::string> wrongExtension(const PathArg& output,
                                          const std::vector<std::string>& extensions,
                                          const std::string& format) {
  std::string ext = output.path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const std::string& e : extensions)
    if (ext == e) return std::nullopt;
  std::string expected;
  for (std::size_t i = 0; i < extensions.size(); ++i)
    expected += (i == 0 ? "" : i + 1 == extensions.size() ? " or " : ", ") + extensions[i];
  return quoted(output) + ": extension '" + ext + "', expected " + expected + " (" + format + ")";
}

void addInputs(std::vector<PathArg>& inputs, const std::string& option,
               const std::vector<std::filesystem::path>& files) {
  for (const auto& f : files) inputs.push_back({option, f});
}

}  // namespace procam::cli
