#include "firmware_host/cli/args.hpp"

#include "firmware_host/cli/print_error.hpp"

#include <cstdio>
#include <deque>
#include <stdexcept>

#include <CLI/CLI.hpp>

#include "firmware_host/cli/print_error.hpp"
#include "firmware_host/cli/usage_formatter.hpp"

namespace procam::cli {

// CLI11 finds the options and their values, keeps --help, required options and stray arguments;
// each option's own parser reads its text as soon as CLI11 has it (trigger_on_parse), so the
// first bad argument on the line is the one reported, and CLI11's own messages never reach the
// user: every refusal is worded here.
struct ArgParser::Impl {
  struct Spec {
    std::string name, metavar;
    bool required = false;
    bool is_flag = false;
    Store store;
    int seen = 0;
  };

  explicit Impl(std::string program, std::string summary)
      : app(std::move(summary), std::move(program)) {
    app.formatter(std::make_shared<UsageFormatter>());
    app.set_help_flag();  // ours below: it stops the parse where it stands
    app.add_flag_callback(
           "--help", [] { throw CLI::CallForHelp(); }, "show this help and exit")
        ->trigger_on_parse();
  }

  // The check CLI11 runs on each value as it is parsed: the message, or "" when it was read.
  std::string read(Spec& s, const std::string& text) {
    if (++s.seen > 1)
      failure = "option " + s.name + " given twice";
    else if (s.is_flag && text != "true")
      failure = "option " + s.name + " takes no value";
    else if (auto msg = s.store(s.name, text))
      failure = std::move(*msg);
    else
      return {};
    return *failure;
  }

  CLI::Option* add(Spec spec, std::string help) {
    specs.push_back(std::move(spec));
    Spec& s = specs.back();
    CLI::Option* o = s.is_flag ? app.add_flag(s.name) : app.add_option(s.name);
    o->description(std::move(help))->trigger_on_parse();
    o->check(CLI::Validator([this, &s](std::string& text) { return read(s, text); }, ""));
    return o;
  }

  const Spec* find(const std::string& name) const {
    for (const auto& s : specs)
      if (s.name == name) return &s;
    return nullptr;
  }

  // The message for a refusal CLI11 noticed itself; our parsers' messages come first.
  std::string describe(const CLI::ParseError& e, int argc, char** argv) const {
    if (failure) return *failure;
    // A stray word is more likely the cause of a missing option than the other way round (a
    // misspelt --unti leaves --unit missing), so it is reported first.
    if (const auto extras = app.remaining(); !extras.empty()) {
      const std::string& word = extras.front();
      if (word.size() > 1 && word[0] == '-')
        return "unknown option '" + word.substr(0, word.find('=')) + "'";
      return "unexpected argument '" + word + "'";
    }
    if (dynamic_cast<const CLI::RequiredError*>(&e)) {
      for (const auto& s : specs)
        if (s.required && s.seen == 0) return "missing required option " + s.name + " " + s.metavar;
    }
    // CLI11 throws this one only when the line ends where an option's value should be.
    if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && argc > 1) {
      const std::string last = argv[argc - 1];
      if (const Spec* s = find(last.substr(0, last.find('='))); s && !s->is_flag)
        return "option " + s->name + " needs a value (" + s->metavar + ")";
    }
    return e.what();
  }

  CLI::App app;
  std::deque<Spec> specs;  // a deque: the checks keep references to their specs
  std::vector<std::string> positional_values;
  std::optional<std::string> failure;
};

ArgParser::ArgParser(std::string program, std::string summary)
    : impl_(std::make_unique<Impl>(std::move(program), std::move(summary))) {}

ArgParser::~ArgParser() = default;

void ArgParser::addOption(std::string name, std::string metavar, std::string help, Need need,
                          Store store) {
  if (need.default_text) {
    // A default its own parser refuses is a mistake in the program, not in the user's input.
    if (auto msg = store(name, *need.default_text))
      throw std::logic_error(impl_->app.get_name() + ": default of " + name + ": " + *msg);
  }
  CLI::Option* o = impl_->add({name, metavar, need.required, false, std::move(store)}, help);
  o->type_name(metavar);
  if (need.required) o->required();
  if (need.default_text) o->default_str(*need.default_text);
}

ArgParser& ArgParser::flag(std::string name, std::string help, bool& target) {
  impl_->add({std::move(name), "", false, true,
              [&target](const std::string&, const std::string&) -> std::optional<std::string> {
                target = true;
                return std::nullopt;
              }},
             std::move(help));
  return *this;
}

ArgParser& ArgParser::positional(std::string metavar, std::string help) {
  impl_->app.add_option(std::move(metavar), impl_->positional_values)->description(std::move(help));
  return *this;
}

std::optional<int> ArgParser::parse(int argc, char** argv) {
  try {
    impl_->app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(usage().c_str(), stdout);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    const std::string& prog = program();
    printError(prog, impl_->describe(e, argc, argv) + "\n(see " + prog + " --help)");
    return kExitBadInput;
  }
  return std::nullopt;
}

bool ArgParser::has(const std::string& name) const {
  const Impl::Spec* s = impl_->find(name);
  return s && s->seen > 0;
}

int ArgParser::refuse(const std::string& name, const std::string& expected) const {
  const CLI::Option* o = impl_->app.get_option_no_throw(name);
  std::string text;
  if (o && !o->results().empty())
    text = o->results().front();
  else if (o)
    text = o->get_default_str();
  const std::string& prog = program();
  printError(prog, name + " '" + text + "': expected " + expected + "\n(see " + prog + " --help)");
  return kExitBadInput;
}

const std::vector<std::string>& ArgParser::positionals() const {
  return impl_->positional_values;
}

std::string ArgParser::usage() const {
  return impl_->app.help();
}

const std::string& ArgParser::program() const {
  return impl_->app.get_name();
}

}  // namespace procam::cli
