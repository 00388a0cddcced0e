// procam: the command-line tool. Each subcommand lives in its own file under commands/.
#include <algorithm>
#include <cstdio>
#include <string>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/guarded_main.hpp"
#include "firmware_host/cli/print_error.hpp"

namespace {

void printHelp() {
  auto commands = procam::cli::commandRegistry();
  std::sort(commands.begin(), commands.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::printf("usage: procam <command> [options]   (procam <command> --help for its options)\n\n");
  std::printf("Controller tools for ceiling-mounted projector-camera units.\n\ncommands:\n");
  for (const auto& c : commands)
    std::printf("  %-12.*s %.*s\n", static_cast<int>(c.name.size()), c.name.data(),
                static_cast<int>(c.summary.size()), c.summary.data());
}

int run(int argc, char** argv) {
  if (argc < 2) {
    printHelp();
    return procam::cli::kExitBadInput;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    printHelp();
    return procam::cli::kExitOk;
  }
  for (const auto& c : procam::cli::commandRegistry()) {
    if (c.name == name) {
      std::string program = "procam " + name;
      argv[1] = program.data();
      return c.run(argc - 1, argv + 1);
    }
  }
  procam::cli::printError("procam", "unknown command '" + name + "' (see procam --help)");
  return procam::cli::kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string program = argc >= 2 ? "procam " + std::string(argv[1]) : "procam";
  return procam::cli::guardedMain(program, [&] { return run(argc, argv); });
}
