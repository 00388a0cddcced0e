#pragma once
// Runs a program as a user would (through /bin/sh), capturing its exit code and its output, for
// tests of the command-line programs.
#include <string>

namespace procam::test {

struct CommandResult {
  int exit_code = -1;
  std::string out;  // stdout and stderr together, in the order written
};

CommandResult runCommand(const std::string& command_line);

}  // namespace procam::test
