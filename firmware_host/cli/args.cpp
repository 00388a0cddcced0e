#include "firmware_host/cli/args.hpp"

#include <cstdio>
#include <sstream>

namespace procam::cli {

ArgParser::ArgParser(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {
  flag("--help", "show this help and exit");
}

ArgParser& ArgParser::option(std::string name, std::string metavar, std::string help, bool required,
                             std::optional<std::string> default_value) {
  Spec s;
  s.name = std::move(name);
  s.metavar = std::move(metavar);
  s.help = std::move(help);
  s.takes_value = true;
  s.required = required;
  s.default_value = std::move(default_value);
  specs_.push_back(std::move(s));
  return *this;
}

ArgParser& ArgParser::flag(std::string name, std::string help) {
  Spec s;
  s.name = std::move(name);
  s.help = std::move(help);
  specs_.push_back(std::move(s));
  return *this;
}

ArgParser& ArgParser::positional(std::string metavar, std::string help) {
  positional_metavar_ = std::move(metavar);
  positional_help_ = std::move(help);
  return *this;
}

ArgParser::Spec* ArgParser::find(const std::string& name) {
  for (auto& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

const ArgParser::Spec* ArgParser::find(const std::string& name) const {
  for (const auto& s : specs_)
    if (s.name == name) return &s;
  return nullptr;
}

std::string ArgParser::usage() const {
  std::ostringstream out;
  out << "usage: " << program_;
  for (const auto& s : specs_) {
    if (s.name == "--help") continue;
    const std::string part = s.name + (s.takes_value ? " " + s.metavar : "");
    out << (s.required ? " " + part : " [" + part + "]");
  }
  if (!positional_metavar_.empty()) out << " " << positional_metavar_ << "...";
  out << "\n\n" << summary_ << "\n\noptions:\n";
  for (const auto& s : specs_) {
    std::string left = "  " + s.name + (s.takes_value ? " " + s.metavar : "");
    if (left.size() < 26) left.resize(26, ' ');
    out << left << " " << s.help;
    if (s.default_value) out << " (default " << *s.default_value << ")";
    if (s.required) out << " (required)";
    out << "\n";
  }
  if (!positional_metavar_.empty())
    out << "  " << positional_metavar_ << "  " << positional_help_ << "\n";
  return out.str();
}

std::optional<int> ArgParser::parse(int argc, char** argv) {
  auto fail = [&](const std::string& msg) {
    std::fprintf(stderr, "%s: %s\n(see %s --help)\n", program_.c_str(), msg.c_str(),
                 program_.c_str());
    return std::optional<int>(kExitBadInput);
  };
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0 || arg == "--") {
      if (positional_metavar_.empty()) return fail("unexpected argument '" + arg + "'");
      positional_values_.push_back(arg);
      continue;
    }
    std::optional<std::string> inline_value;
    if (auto eq = arg.find('='); eq != std::string::npos) {
      inline_value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
    }
    Spec* s = find(arg);
    if (!s) return fail("unknown option '" + arg + "'");
    if (s->name == "--help") {
      std::fputs(usage().c_str(), stdout);
      return kExitOk;
    }
    if (s->seen) return fail("option " + arg + " given twice");
    s->seen = true;
    if (!s->takes_value) {
      if (inline_value) return fail("option " + arg + " takes no value");
      continue;
    }
    if (inline_value) {
      s->value = *inline_value;
    } else if (i + 1 < argc) {
      s->value = argv[++i];
    } else {
      return fail("option " + arg + " needs a value (" + s->metavar + ")");
    }
  }
  for (const auto& s : specs_)
    if (s.required && !s.seen) return fail("missing required option " + s.name + " " + s.metavar);
  return std::nullopt;
}

bool ArgParser::has(const std::string& name) const {
  const Spec* s = find(name);
  return s && s->seen;
}

std::optional<std::string> ArgParser::get(const std::string& name) const {
  const Spec* s = find(name);
  if (!s) return std::nullopt;
  if (s->value) return s->value;
  return s->default_value;
}

std::string ArgParser::getOr(const std::string& name, const std::string& fallback) const {
  auto v = get(name);
  return v ? *v : fallback;
}

}  // namespace procam::cli
