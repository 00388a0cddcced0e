#pragma once
// The command-line parser every procam program shares, over CLI11 (CLI::App stays inside
// args.cpp, so a command compiles without CLI11's headers). A program declares each option with
// the variable it fills and the parser that reads its text (numbers.hpp, choices.hpp,
// endpoint.hpp, duration.hpp); parse() fills them, prints --help, and turns anything it does not
// understand into one line naming the program, the option, the value and what was expected,
// followed by "(see PROG --help)", exit code 2.
#include <concepts>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace procam::cli {

// Exit codes shared by all programs.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure =
    1;  // the job ran and found problems (violations, failed checks)
inline constexpr int kExitBadInput = 2;  // usage errors and malformed input files

// Whether an option must be given, or the text it has when it is not (shown in --help and read
// into the option's variable when it is declared).
struct Need {
  bool required = false;
  std::optional<std::string> default_text;
};
inline Need required() {
  return {true, std::nullopt};
}
inline Need byDefault(std::string text) {
  return {false, std::move(text)};
}

// A value parser: (option name, text) -> the value, or the whole message "--opt 'text': expected
// ..." (the vision and cli parsers all have this form).
template <class Parse, class Target>
concept ParserFor = requires(Parse p, Target& t, const std::string& s) {
  { p(s, s).has_value() } -> std::convertible_to<bool>;
  { p(s, s).error() } -> std::convertible_to<std::string>;
  t = std::move(*p(s, s));
};

class ArgParser {
 public:
  ArgParser(std::string program, std::string summary);
  ~ArgParser();
  ArgParser(const ArgParser&) = delete;
  ArgParser& operator=(const ArgParser&) = delete;

  // An option whose value `read` reads into `target` (a T or a std::optional<T>); `target` keeps
  // what it holds unless the option is given or has a default.
  template <class Target, class Parse>
  requires ParserFor<Parse, Target> ArgParser& option(std::string name, std::string metavar,
                                                      std::string help, Target& target, Parse read,
                                                      Need need = {}) {
    addOption(std::move(name), std::move(metavar), std::move(help), std::move(need),
              [&target, read](const std::string& opt,
                              const std::string& text) -> std::optional<std::string> {
                auto value = read(opt, text);
                if (!value) return std::string(value.error());
                target = std::move(*value);
                return std::nullopt;
              });
    return *this;
  }
  // An option taking any text (a file, a folder, a token) into a string, path or optional.
  template <class Target>
  requires std::assignable_from<Target&, const std::string&> ArgParser& option(
      std::string name, std::string metavar, std::string help, Target& target, Need need = {}) {
    addOption(std::move(name), std::move(metavar), std::move(help), std::move(need),
              [&target](const std::string&, const std::string& text) -> std::optional<std::string> {
                target = text;
                return std::nullopt;
              });
    return *this;
  }
  // A switch ("--fifo"): `target` becomes true when it is given.
  ArgParser& flag(std::string name, std::string help, bool& target);
  // Trailing positional arguments are refused unless allowed; they land in positionals().
  ArgParser& positional(std::string metavar, std::string help);

  // Returns an exit code when the program should stop now (--help printed: 0; error printed: 2),
  // or nullopt when the arguments were understood.
  std::optional<int> parse(int argc, char** argv);

  // Whether the option was on the command line (a default does not count).
  bool has(const std::string& name) const;
  // Refuses a value the option's parser accepted but the program cannot use here (a range that
  // depends on another option): the same message as a bad value; returns kExitBadInput.
  int refuse(const std::string& name, const std::string& expected) const;
  const std::vector<std::string>& positionals() const;
  std::string usage() const;
  const std::string& program() const;

 private:
  // Reads the text into the option's variable; the message when it cannot.
  using Store =
      std::function<std::optional<std::string>(const std::string& opt, const std::string& text)>;
  void addOption(std::string name, std::string metavar, std::string help, Need need, Store store);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace procam::cli
