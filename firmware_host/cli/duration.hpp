#pragma once
// Durations on the command line carry their unit: "694us", "16.7ms", "10s", "500000ns". The
// parser has ArgParser::option's value-parser form: args.option("--period", "DURATION", ...,
// period, cli::parseDuration, cli::byDefault("694us")).
#include <expected>
#include <string>

#include "sched/time.hpp"

namespace procam::cli {

std::expected<sched::Nanos, std::string> parseDuration(const std::string& option,
                                                       const std::string& text);

}  // namespace procam::cli
