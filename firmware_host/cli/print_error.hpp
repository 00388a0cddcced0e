#pragma once
// A program's error line, "PROGRAM: message", on stderr, with the message made safe for a
// terminal (vision/printable_text.hpp): messages quote values from files and peers.
#include <string>

namespace procam::cli {

void printError(const std::string& program, const std::string& message);

}  // namespace procam::cli
