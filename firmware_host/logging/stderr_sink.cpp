#include "firmware_host/logging/stderr_sink.hpp"

#include <string>

namespace procam::logging {
namespace {

// Back to the start of the line and erase it: the progress line is redrawn in place.
constexpr std::string_view kClearLine = "\r\033[K";

void put(std::FILE* out, std::string_view text) {
  std::fwrite(text.data(), 1, text.size(), out);
}

}  // namespace

std::string_view levelPrefix(spdlog::level::level_enum level, std::string_view message) {
  std::string_view word;
  if (level == spdlog::level::warn)
    word = "warning: ";
  else if (level == spdlog::level::err)
    word = "error: ";
  else if (level == spdlog::level::critical)
    word = "critical: ";
  return message.starts_with(word) ? std::string_view() : word;
}

void StderrSink::drawProgress(std::string_view line) {
  if (!terminal_) return;
  std::lock_guard lock(mutex_);
  put(out_, kClearLine);
  put(out_, line);
  std::fflush(out_);
  progress_shown_ = true;
}

void StderrSink::endProgress() {
  std::lock_guard lock(mutex_);
  if (!progress_shown_) return;
  put(out_, "\n");
  std::fflush(out_);
  progress_shown_ = false;
}

void StderrSink::sink_it_(const spdlog::details::log_msg& msg) {
  const std::string_view text(msg.payload.data(), msg.payload.size());
  // What the program printed before the message comes before it, also where stdout is a
  // buffered pipe (the tests and a log file read both together).
  std::fflush(stdout);
  if (progress_shown_) {
    // The next progress update draws the line again, below this message.
    put(out_, kClearLine);
    progress_shown_ = false;
  }
  std::string line(msg.logger_name.data(), msg.logger_name.size());
  line += ": ";
  line += levelPrefix(msg.level, text);
  if (filter_ != nullptr)
    line += filter_(text);
  else
    line += text;
  line += '\n';
  put(out_, line);
  std::fflush(out_);
}

void StderrSink::flush_() {
  std::fflush(out_);
}

}  // namespace procam::logging
