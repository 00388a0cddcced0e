#pragma once
// Every program's main runs its body through guardedMain, so nothing that escapes it (an
// exception from a library, an allocation that fails, an exception leaving a thread) ends the
// process with a signal or std::terminate's abort. The program prints one line, "PROGRAM:
// stopped: what: expected ...", and exits with the code of the rule in README.md: 2 when the
// input was the cause (kExitBadInput), 1 when the machine was (out of memory, a file system or
// device error: kExitFailure).
#include <exception>
#include <functional>
#include <string>

namespace procam::cli {

int guardedMain(const std::string& program, const std::function<int()>& body);

// How an escaped exception is reported: the exit code and the line (without the program name).
struct Escaped {
  int exit_code;
  std::string message;
};
Escaped describeEscaped(std::exception_ptr error);

}  // namespace procam::cli
