// procam plan: builds a unit's slot plan, prints it and checks it against the unit (I1-I7).
#include <cstdio>
#include <optional>
#include <string>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/command_registry.hpp"
#include "firmware_host/cli/print_error.hpp"
#include "firmware_host/daemon/plan_table.hpp"
#include "hw/unit_description.hpp"
#include "sched/plan_builder.hpp"
#include "sched/plan_validator.hpp"

namespace {

int runPlan(int argc, char** argv) {
  procam::cli::ArgParser args(
      argv[0],
      "Builds the slot plan of a unit, prints it as a table with a summary line and checks it\n"
      "against the unit's limits (invariants I1-I7). Exit 0: valid; 1: every violation listed;\n"
      "2: bad arguments or unit file.");
  std::string file;
  std::optional<std::string> kind;
  args.option("--unit", "FILE", "unit description (YAML, docs/unit_description.md)", file,
              procam::cli::required());
  // The kinds' names and what each needs of the unit are the plan builder's
  // (sched::parsePlanKind), read once the unit file gives the plan they start from.
  args.option("--kind", "KIND",
              "plan to build: display, hidden, fast or calibration (default: the unit's plan.kind)",
              kind);
  if (auto rc = args.parse(argc, argv)) return *rc;

  auto unit = procam::hw::loadUnitFile(file);
  if (!unit) {
    std::fprintf(stderr, "%s\n", unit.error().c_str());  // "FILE:LINE: ..." lines, printable
    return procam::cli::kExitBadInput;
  }
  procam::sched::PlanRequest request = unit->plan;
  if (kind) {
    auto chosen = procam::sched::parsePlanKind(*kind, request);
    if (!chosen) {
      procam::cli::printError(args.program(), "--kind: " + chosen.error());
      return procam::cli::kExitBadInput;
    }
    request = *chosen;
  }
  auto plan = procam::sched::buildPlan(request, unit->timing);
  if (!plan) {
    procam::cli::printError(file, plan.error());
    return procam::cli::kExitBadInput;
  }
  std::fputs(procam::host::formatPlanTable(*plan, unit->timing).c_str(), stdout);
  std::fputs(procam::host::formatPlanSummary(*plan, unit->timing).c_str(), stdout);
  const auto violations = procam::sched::validatePlan(*plan, unit->timing);
  std::fputs(procam::host::formatViolations(violations).c_str(), stdout);
  return violations.empty() ? procam::cli::kExitOk : procam::cli::kExitFailure;
}

}  // namespace

PROCAM_COMMAND("plan", "print a unit's slot plan and check it (I1-I7)", runPlan);
