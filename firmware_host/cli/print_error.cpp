#include "firmware_host/cli/print_error.hpp"

#include <cstdio>

#include "vision/printable_text.hpp"

namespace procam::cli {

void printError(const std::string& program, const std::string& message) {
  const std::string line = vision::printable(program + ": " + message) + "\n";
  std::fwrite(line.data(), 1, line.size(), stderr);
}

std::string printableMessage(std::string_view message) {
  return vision::printable(message);
}

}  // namespace procam::cli
