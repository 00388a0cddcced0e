#pragma once
// The programs' log (docs/ARCHITECTURE.md, "Logging"): spdlog's default logger, set up once per
// program by setupLogging. On a terminal or a pipe every line goes to stderr as the programs have
// always written them, "procamd: message", with "warning: " or "error: " after the name for
// problems; when systemd runs the program (its stderr is the journal's stream) the lines go to
// the journal instead, the level as the syslog priority. PROCAM_LOG_LEVEL picks the level.
// Code logs with spdlog's own calls (spdlog::info, spdlog::warn, spdlog::error, spdlog::debug).
#include <sys/types.h>

#include <cstdio>
#include <expected>
#include <memory>
#include <string>
#include <string_view>

#include <spdlog/spdlog.h>

#include "firmware_host/logging/stderr_sink.hpp"

namespace procam::logging {

enum class Output {
  Terminal,  // stderr is a terminal: the progress line (progress.hpp) is drawn
  Pipe,      // a pipe or a file: plain lines, never an escape code
  Journal,   // systemd's journal, through sd_journal_send
};

// The level a PROCAM_LOG_LEVEL value names: trace, debug, info, warn, error or off; empty (the
// variable unset) is info. Anything else is refused with a message saying what was expected.
std::expected<spdlog::level::level_enum, std::string> parseLevel(std::string_view name);

// systemd's convention (systemd.exec(5), $JOURNAL_STREAM): the device and inode numbers of the
// stream it connected the program's stdout and stderr to, "DEVICE:INODE" in decimal. A program
// whose stderr is that file logs to the journal directly; one whose stderr was redirected
// elsewhere (a shell under a systemd session inherits the variable) does not.
bool journalStreamNames(std::string_view journal_stream, dev_t device, ino_t inode);

// Where stderr goes now: the journal when $JOURNAL_STREAM names the file stderr is open on
// (fstat), else a terminal (isatty) or anything else.
Output stderrOutput();

// A logger named after the program (the prefix of each line, the journal's SYSLOG_IDENTIFIER),
// at level info. Terminal and Pipe write to `out`; Journal ignores it.
// `filter` rewrites each message on a terminal or a pipe (stderr_sink.hpp).
std::shared_ptr<spdlog::logger> makeLogger(const std::string& program, Output output,
                                           std::FILE* out = stderr, MessageFilter filter = nullptr);

// Once per program, before anything logs: makes the default logger for stderrOutput() at the
// level of PROCAM_LOG_LEVEL. A bad level still sets the logger up (at info), so the caller can
// log the returned message and exit.
std::expected<void, std::string> setupLogging(const std::string& program,
                                              MessageFilter filter = nullptr);

}  // namespace procam::logging
