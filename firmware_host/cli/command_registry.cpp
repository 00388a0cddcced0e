#include "firmware_host/cli/command_registry.hpp"

namespace procam::cli {

std::vector<Command>& commandRegistry() {
  static std::vector<Command> commands;  // function-local: safe from static-order problems
  return commands;
}

bool registerCommand(Command command) {
  commandRegistry().push_back(command);
  return true;
}

}  // namespace procam::cli
