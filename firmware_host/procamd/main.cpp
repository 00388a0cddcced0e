// procamd: the unit daemon. Loads a unit description, builds and validates its slot plan, and
// runs the executive. With --simulate everything runs on the lockstep simulated clock (no
// hardware needed); later stages add the simulated office's devices behind the same interfaces.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/duration.hpp"
#include "firmware_host/host/daemon_run.hpp"

int main(int argc, char** argv) {
  using namespace procam;
  cli::ArgParser args(
      "procamd",
      "The projector-camera unit daemon: builds and validates the unit's slot plan "
      "and runs the fixed-period executive (on the simulated clock with --simulate).");
  args.option("--unit", "FILE", "unit description (YAML, see docs/unit_description.md)", true)
      .flag("--simulate", "run on the simulated clock with simulated devices (no hardware)")
      .option("--duration", "DURATION", "how long to run (simulated time with --simulate)", false,
              "10s")
      .option("--latency-histogram", "FILE",
              "simulation: inject wake latency drawn from a cyclictest histogram file")
      .option("--seed", "N", "simulation: seed for injected randomness", false, "1");
  if (auto rc = args.parse(argc, argv)) return *rc;

  host::DaemonOptions opts;
  opts.unit_file = *args.get("--unit");
  opts.simulate = args.has("--simulate");
  auto duration = cli::parseDuration("--duration", *args.get("--duration"));
  if (!duration) {
    std::fprintf(stderr, "procamd: %s\n", duration.error().c_str());
    return cli::kExitBadInput;
  }
  opts.duration = *duration;
  opts.latency_histogram = args.getOr("--latency-histogram", "");
  char* end = nullptr;
  const std::string seed = *args.get("--seed");
  opts.seed = std::strtoull(seed.c_str(), &end, 10);
  if (seed.empty() || *end != '\0') {
    std::fprintf(stderr, "procamd: --seed '%s': expected a whole number\n", seed.c_str());
    return cli::kExitBadInput;
  }
  opts.progress = isatty(STDERR_FILENO) != 0;
  return host::runDaemon(opts);
}
