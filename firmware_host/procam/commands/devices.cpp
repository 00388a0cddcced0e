// procam devices: what is attached to this unit, with a clear line for anything present but not
// usable (permissions, missing udev rule). Exit 1 when any device reported a problem.
#include <cstdio>
#include <cstdlib>

#include "drivers/device_inventory.hpp"
#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"

namespace procam {
namespace {

int runDevices(int argc, char** argv) {
  cli::ArgParser args(argv[0],
                      "Lists V4L2 nodes with their formats, libcamera cameras, GPIO chips and "
                      "lines, DLP controllers on USB with firmware versions, and KMS connectors.");
  bool no_dlp_version = false, no_gpio_lines = false;
  args.flag("--no-dlp-version", "do not open DLP controllers to read their firmware version",
            no_dlp_version)
      .flag("--no-gpio-lines", "list GPIO chips without one line per GPIO line", no_gpio_lines);
  if (auto rc = args.parse(argc, argv)) return *rc;
  // libcamera logs its start-up at INFO on stderr; a technician wants only the inventory.
  setenv("LIBCAMERA_LOG_LEVELS", "*:ERROR", 0);
  drivers::InventoryOptions options;
  options.query_dlp_versions = !no_dlp_version;
  options.gpio_lines = !no_gpio_lines;
  bool problem = false;
  for (const auto& line : drivers::listDevices(options)) {
    std::printf("%-10s %s%s\n", line.kind.c_str(), line.problem ? "PROBLEM: " : "",
                line.text.c_str());
    problem |= line.problem;
  }
  return problem ? cli::kExitFailure : cli::kExitOk;
}

}  // namespace
}  // namespace procam

PROCAM_COMMAND("devices", "list attached cameras, GPIO chips, DLP controllers and displays",
               procam::runDevices);
