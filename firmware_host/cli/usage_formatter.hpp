#pragma once
// --help for every procam program, from CLI11's option declarations, in the layout the programs
// have always printed: a usage line (required options bare, others in brackets), the summary,
// then one line an option with its metavar, help, default and whether it is required.
#include <functional>  // CLI11 2.1.2's FormatterFwd.hpp uses std::function without including it
#include <string>

#include <CLI/FormatterFwd.hpp>

namespace procam::cli {

class UsageFormatter final : public CLI::FormatterBase {
 public:
  std::string make_help(const CLI::App* app, std::string name,
                        CLI::AppFormatMode mode) const override;
};

}  // namespace procam::cli
