#pragma once
// A program's error line, "PROGRAM: message", on stderr, with the message made safe for a
// terminal (vision/printable_text.hpp): messages quote values from files and peers.
#include <string>
#include <string_view>

namespace procam::cli {

void printError(const std::string& program, const std::string& message);

// The same rewriting for a message the log writes (logging::setupLogging's filter).
std::string printableMessage(std::string_view message);

}  // namespace procam::cli
