#include "firmware_host/cli/usage_formatter.hpp"

#include <sstream>

#include <CLI/CLI.hpp>

namespace procam::cli {
namespace {

// "--unit FILE", or "--fifo" for a switch.
std::string withMetavar(const CLI::Option& o) {
  const std::string metavar = o.get_type_name();
  return o.get_expected_max() == 0 || metavar.empty() ? o.get_name() : o.get_name() + " " + metavar;
}

}  // namespace

std::string UsageFormatter::make_help(const CLI::App* app, std::string name,
                                      CLI::AppFormatMode) const {
  const auto options = app->get_options();
  std::ostringstream out;
  out << "usage: " << name;
  const CLI::Option* positional = nullptr;
  for (const CLI::Option* o : options) {
    if (o->get_positional()) {
      positional = o;
      continue;
    }
    if (o->get_name() == "--help") continue;
    const std::string part = withMetavar(*o);
    out << (o->get_required() ? " " + part : " [" + part + "]");
  }
  if (positional) out << " " << positional->get_name() << "...";
  out << "\n\n" << app->get_description() << "\n\noptions:\n";
  for (const CLI::Option* o : options) {
    if (o->get_positional()) continue;
    std::string left = "  " + withMetavar(*o);
    if (left.size() < 26) left.resize(26, ' ');
    out << left << " " << o->get_description();
    if (!o->get_default_str().empty()) out << " (default " << o->get_default_str() << ")";
    if (o->get_required()) out << " (required)";
    out << "\n";
  }
  if (positional)
    out << "  " << positional->get_name() << "  " << positional->get_description() << "\n";
  return out.str();
}

}  // namespace procam::cli
