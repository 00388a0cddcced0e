#pragma once
// Subcommands of the `procam` tool register themselves here, one file each under
// firmware_host/procam/commands/, so adding a command touches no shared file.
#include <string_view>
#include <vector>

namespace procam::cli {

struct Command {
  std::string_view name;
  std::string_view summary;
  // argv[0] is "procam <name>"; returns the process exit code.
  int (*run)(int argc, char** argv);
};

std::vector<Command>& commandRegistry();
bool registerCommand(Command command);

}  // namespace procam::cli

#define PROCAM_CONCAT_INNER(a, b) a##b
#define PROCAM_CONCAT(a, b) PROCAM_CONCAT_INNER(a, b)
// Registers `fn` as `procam <name>` at static-initialisation time.
#define PROCAM_COMMAND(name, summary, fn)                                                  \
  static const bool PROCAM_CONCAT(procam_command_registered_, __LINE__) [[maybe_unused]] = \
      ::procam::cli::registerCommand({name, summary, fn})
