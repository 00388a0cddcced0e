#include "firmware_host/logging/log.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <charconv>
#include <cstdlib>
#include <utility>

#include <spdlog/sinks/systemd_sink.h>

#include "firmware_host/logging/stderr_sink.hpp"

namespace procam::logging {
namespace {

// A whole decimal number and nothing else: JOURNAL_STREAM's halves are written by systemd, so
// anything else is not its variable.
template <typename T>
bool wholeNumber(std::string_view text, T& out) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return !text.empty() && ec == std::errc{} && ptr == end;
}

}  // namespace

std::expected<spdlog::level::level_enum, std::string> parseLevel(std::string_view name) {
  using spdlog::level::level_enum;
  // spdlog's own level::from_str turns an unknown name into "off", which would silence a typo.
  static constexpr std::pair<std::string_view, level_enum> kLevels[] = {
      {"trace", level_enum::trace}, {"debug", level_enum::debug}, {"info", level_enum::info},
      {"warn", level_enum::warn},   {"error", level_enum::err},   {"off", level_enum::off}};
  if (name.empty()) return level_enum::info;
  for (const auto& [text, level] : kLevels)
    if (name == text) return level;
  return std::unexpected("PROCAM_LOG_LEVEL '" + std::string(name) +
                         "': expected trace, debug, info, warn, error or off");
}

bool journalStreamNames(std::string_view journal_stream, dev_t device, ino_t inode) {
  const auto colon = journal_stream.find(':');
  if (colon == std::string_view::npos) return false;
  unsigned long long dev = 0;
  unsigned long long ino = 0;
  return wholeNumber(journal_stream.substr(0, colon), dev) &&
         wholeNumber(journal_stream.substr(colon + 1), ino) &&
         dev == static_cast<unsigned long long>(device) &&
         ino == static_cast<unsigned long long>(inode);
}

Output stderrOutput() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  struct stat st {};
  if (stream != nullptr && ::fstat(STDERR_FILENO, &st) == 0 &&
      journalStreamNames(stream, st.st_dev, st.st_ino))
    return Output::Journal;
  return ::isatty(STDERR_FILENO) != 0 ? Output::Terminal : Output::Pipe;
}

std::shared_ptr<spdlog::logger> makeLogger(const std::string& program, Output output,
                                           std::FILE* out, MessageFilter filter) {
  spdlog::sink_ptr sink;
  if (output == Output::Journal)
    // The message alone: the journal keeps the identifier, priority and time in fields of
    // their own.
    sink = std::make_shared<spdlog::sinks::systemd_sink_mt>(program, false);
  else
    sink = std::make_shared<StderrSink>(out, output == Output::Terminal, filter);
  auto logger = std::make_shared<spdlog::logger>(program, std::move(sink));
  logger->set_level(spdlog::level::info);
  return logger;
}

std::expected<void, std::string> setupLogging(const std::string& program, MessageFilter filter) {
  const char* env = std::getenv("PROCAM_LOG_LEVEL");
  const auto level = parseLevel(env != nullptr ? env : "");
  auto logger = makeLogger(program, stderrOutput(), stderr, filter);
  logger->set_level(level.value_or(spdlog::level::info));
  spdlog::set_default_logger(std::move(logger));
  if (!level) return std::unexpected(level.error());
  return {};
}

}  // namespace procam::logging
