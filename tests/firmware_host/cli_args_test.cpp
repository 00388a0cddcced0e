// The programs' command-line parser (firmware_host/cli/args.hpp over CLI11) and its value
// parsers, without running a program: every refusal is compared whole, so a change of wording,
// of exit code or of the "(see PROG --help)" hint fails here first.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "firmware_host/cli/args.hpp"
#include "firmware_host/cli/choices.hpp"
#include "firmware_host/cli/duration.hpp"
#include "firmware_host/cli/endpoint.hpp"
#include "firmware_host/cli/numbers.hpp"
#include "firmware_host/cli/pixel_size.hpp"

namespace procam::cli {
namespace {

struct Outcome {
  std::optional<int> rc;
  std::string out, err;
};

Outcome parse(ArgParser& args, std::vector<std::string> words) {
  words.insert(words.begin(), "prog");
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  testing::internal::CaptureStdout();
  testing::internal::CaptureStderr();
  Outcome o;
  o.rc = args.parse(static_cast<int>(words.size()), argv.data());
  o.out = testing::internal::GetCapturedStdout();
  o.err = testing::internal::GetCapturedStderr();
  return o;
}

std::string refusal(const std::string& line) {
  return "prog: " + line + "\n(see prog --help)\n";
}

// A small program: a required file, a ranged count, a duration, an address and a switch.
struct Program {
  Program() : args("prog", "Does a thing.") {
    args.option("--unit", "FILE", "unit description", unit, required())
        .option("--count", "N", "how many", count, whole(1, 100), byDefault("3"))
        .option("--period", "DURATION", "how often", period, parseDuration)
        .option("--to", "HOST:PORT", "where to send", to, hostPort(PortZero::kRefused, "h:1"))
        .flag("--fast", "go fast", fast);
  }
  ArgParser args;
  std::string unit;
  int count = 0;
  std::optional<sched::Nanos> period;
  std::optional<HostPort> to;
  bool fast = false;
};

TEST(CliArgs, ReadsTypedValuesInBothForms) {
  Program p;
  const auto o = parse(p.args, {"--unit", "u.yaml", "--count=42", "--period=16.7ms", "--to",
                                "[::1]:8080", "--fast"});
  EXPECT_EQ(o.rc, std::nullopt) << o.err;
  EXPECT_EQ(o.err, "");
  EXPECT_EQ(p.unit, "u.yaml");
  EXPECT_EQ(p.count, 42);
  EXPECT_EQ(p.period, sched::Nanos(16'700'000));
  ASSERT_TRUE(p.to);
  EXPECT_EQ(p.to->host, "::1");
  EXPECT_EQ(p.to->port, 8080);
  EXPECT_EQ(p.to->text(), "[::1]:8080");
  EXPECT_TRUE(p.fast);
  EXPECT_TRUE(p.args.has("--count"));
}

TEST(CliArgs, DefaultsAreReadButNotGiven) {
  Program p;
  const auto o = parse(p.args, {"--unit", "u.yaml"});
  EXPECT_EQ(o.rc, std::nullopt) << o.err;
  EXPECT_EQ(p.count, 3);
  EXPECT_FALSE(p.args.has("--count"));
  EXPECT_FALSE(p.period);
  EXPECT_FALSE(p.to);
  EXPECT_FALSE(p.fast);
}

TEST(CliArgs, BadNumbersNameTheProgramTheOptionTheValueAndTheRange) {
  for (const char* text : {"0", "101", "abc", "12abc", "", "+5", " 5", "1.5", "-3"}) {
    Program p;
    const auto o = parse(p.args, {"--unit", "u.yaml", "--count", text});
    EXPECT_EQ(o.rc, kExitBadInput) << text;
    EXPECT_EQ(o.err, refusal("--count '" + std::string(text) +
                             "': expected a whole number from 1 to 100"));
  }
}

TEST(CliArgs, BadDurations) {
  for (const char* text : {"5parsecs", "10", "-1ms", "0s", "ms", "1e30s", " 5ms"}) {
    Program p;
    const auto o = parse(p.args, {"--unit", "u.yaml", "--period", text});
    EXPECT_EQ(o.rc, kExitBadInput) << text;
    EXPECT_EQ(o.err, refusal("--period '" + std::string(text) +
                             "': expected a positive duration with a unit (ns, us, ms or s), "
                             "e.g. 694us"));
  }
  for (const auto& [text, ns] :
       std::vector<std::pair<std::string, std::int64_t>>{{"694us", 694'000},
                                                         {"10s", 10'000'000'000},
                                                         {"500000ns", 500'000},
                                                         {"1.5ms", 1'500'000}}) {
    auto d = parseDuration("--period", text);
    ASSERT_TRUE(d) << text;
    EXPECT_EQ(d->count(), ns) << text;
  }
}

TEST(CliArgs, HostPortOneParserForEveryAddress) {
  const auto good = parseHostPort("--to", "127.0.0.1:7800", PortZero::kRefused, "e:1");
  ASSERT_TRUE(good);
  EXPECT_EQ(good->host, "127.0.0.1");
  EXPECT_EQ(good->port, 7800);
  EXPECT_TRUE(parseHostPort("--to", "unit.local:65535", PortZero::kRefused, "e:1"));
  for (const char* bad :
       {"host", ":80", "host:", "host:0", "host:65536", "host:8o", "host:-1", "::1:80", "[::1]"})
    EXPECT_FALSE(parseHostPort("--to", bad, PortZero::kRefused, "e:1")) << bad;
  EXPECT_EQ(parseHostPort("--to", "host:0", PortZero::kRefused, "127.0.0.1:7800").error(),
            "--to 'host:0': expected HOST:PORT with a port from 1 to 65535, e.g. 127.0.0.1:7800");
  // A server may ask for any free port.
  const auto any = parseHostPort("--console", "127.0.0.1:0", PortZero::kAnyFree, "e:1");
  ASSERT_TRUE(any);
  EXPECT_EQ(any->port, 0);
  EXPECT_EQ(parseHostPort("--console", "x:65536", PortZero::kAnyFree, "127.0.0.1:8080").error(),
            "--console 'x:65536': expected HOST:PORT with a port from 0 (any free port) to 65535, "
            "e.g. 127.0.0.1:8080");
  Program p;
  const auto o = parse(p.args, {"--unit", "u", "--to", ":80"});
  EXPECT_EQ(o.rc, kExitBadInput);
  EXPECT_EQ(o.err, refusal("--to ':80': expected HOST:PORT with a port from 1 to 65535, e.g. h:1"));
}

TEST(CliArgs, RepeatedUnknownAndMissing) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--unit", "u", "--count", "2", "--count=3"}, "option --count given twice"},
      {{"--unit", "u", "--fast", "--fast"}, "option --fast given twice"},
      {{"--unit", "u", "--bogus"}, "unknown option '--bogus'"},
      {{"--unit", "u", "--bogus=1"}, "unknown option '--bogus'"},
      {{"--unit", "u", "stray"}, "unexpected argument 'stray'"},
      {{"--count", "2"}, "missing required option --unit FILE"},
      // A misspelt option is the cause of the missing one, so it is the one reported.
      {{"--unti", "u"}, "unknown option '--unti'"},
      {{"--unit", "u", "--count"}, "option --count needs a value (N)"},
      {{"--unit", "u", "--fast=yes"}, "option --fast takes no value"},
  };
  for (const auto& [words, message] : cases) {
    Program p;
    const auto o = parse(p.args, words);
    EXPECT_EQ(o.rc, kExitBadInput) << message;
    EXPECT_EQ(o.err, refusal(message));
    EXPECT_EQ(o.out, "");
  }
}

TEST(CliArgs, TheFirstBadArgumentOnTheLineIsReported) {
  // --period is declared after --count but comes first on the line.
  Program p;
  const auto o = parse(p.args, {"--unit", "u", "--period", "x", "--count", "0"});
  EXPECT_EQ(o.err, refusal("--period 'x': expected a positive duration with a unit (ns, us, ms or "
                           "s), e.g. 694us"));
  // --help stops the parse where it stands: what follows it is not looked at.
  Program q;
  const auto h = parse(q.args, {"--help", "--count", "0"});
  EXPECT_EQ(h.rc, kExitOk);
  EXPECT_EQ(h.err, "");
}

TEST(CliArgs, HelpPrintsUsageAndExitsZero) {
  Program p;
  const auto o = parse(p.args, {"--help"});  // before the missing --unit is noticed
  EXPECT_EQ(o.rc, kExitOk);
  EXPECT_EQ(o.err, "");
  EXPECT_EQ(o.out,
            "usage: prog --unit FILE [--count N] [--period DURATION] [--to HOST:PORT] [--fast]\n"
            "\n"
            "Does a thing.\n"
            "\n"
            "options:\n"
            "  --help                   show this help and exit\n"
            "  --unit FILE              unit description (required)\n"
            "  --count N                how many (default 3)\n"
            "  --period DURATION        how often\n"
            "  --to HOST:PORT           where to send\n"
            "  --fast                   go fast\n");
}

TEST(CliArgs, PositionalsWhenDeclared) {
  ArgParser args("prog", "Files.");
  std::string first;
  args.option("--points", "FILE", "first map", first, required()).positional("FILE", "more maps");
  const auto o = parse(args, {"--points", "a.tiff", "b.tiff", "c.tiff"});
  EXPECT_EQ(o.rc, std::nullopt) << o.err;
  EXPECT_EQ(first, "a.tiff");
  EXPECT_EQ(args.positionals(), (std::vector<std::string>{"b.tiff", "c.tiff"}));
}

TEST(CliArgs, RefuseWordsAPostParseCheckLikeABadValue) {
  Program p;
  ASSERT_EQ(parse(p.args, {"--unit", "u", "--count", "7"}).rc, std::nullopt);
  testing::internal::CaptureStderr();
  EXPECT_EQ(p.args.refuse("--count", "60 to 100"), kExitBadInput);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), refusal("--count '7': expected 60 to 100"));
}

TEST(CliArgs, DecimalsListsChoicesAndSizes) {
  const auto fov = decimal(1, 170, "degrees between 1 and 170", Ends::kOpen);
  EXPECT_EQ(*fov("--fov", "60"), 60.0);
  EXPECT_FALSE(fov("--fov", "170"));  // open: the ends themselves are refused
  EXPECT_FALSE(fov("--fov", "1"));
  EXPECT_EQ(fov("--fov", "inf").error(), "--fov 'inf': expected degrees between 1 and 170");
  const auto level = decimal(0, 65535, "a number from 0 to 65535");
  EXPECT_EQ(*level("--l", "0"), 0.0);
  EXPECT_EQ(*level("--l", "65535"), 65535.0);
  EXPECT_FALSE(level("--l", "40x"));
  EXPECT_FALSE(level("--l", "nan"));

  const auto eye = numbers<3>("X,Y,Z (three numbers in mm)");
  EXPECT_EQ(*eye("--eye", "1,-2.5,3e2"), (std::array<double, 3>{1, -2.5, 300}));
  for (const char* bad : {"0,0", "1,2,3,4", "1,,3", "1,2,x", ""})
    EXPECT_EQ(eye("--eye", bad).error(),
              "--eye '" + std::string(bad) + "': expected X,Y,Z (three numbers in mm)");

  const auto mode = oneOf({"both", "cols", "rows"});
  EXPECT_EQ(*mode("--m", "cols"), "cols");
  EXPECT_EQ(mode("--m", "depth").error(), "--m 'depth': expected both, cols or rows");
  EXPECT_EQ(wordList({"a"}), "a");
  EXPECT_EQ(wordList({"a", "b"}), "a or b");

  const auto id =
      whole<std::uint32_t>(0, 0xffffffffu, "a V4L2 control id (0x...)", Radix::kDecimalOrHex);
  EXPECT_EQ(*id("--id", "0x009a0901"), 0x009a0901u);
  EXPECT_EQ(*id("--id", "17"), 17u);
  EXPECT_FALSE(id("--id", "0x"));
  EXPECT_FALSE(id("--id", "0x1g"));
  EXPECT_FALSE(whole<int>(0, 9)("--n", "0x5"));  // hex only where the option says so

  const auto eye_size = pixelSize(16, 8192, "WxH with 16 to 8192 pixels each");
  EXPECT_EQ(*eye_size("--s", "160x120"), cv::Size(160, 120));
  EXPECT_EQ(eye_size("--s", "12x9").error(),
            "--s '12x9': expected WxH with 16 to 8192 pixels each");
  EXPECT_FALSE(pixelSize()("--proj", "64by32"));
}

TEST(CliArgs, ADefaultItsParserRefusesIsAProgrammingError) {
  ArgParser args("prog", "Bad default.");
  int n = 0;
  EXPECT_THROW(args.option("--n", "N", "n", n, whole(1, 5), byDefault("9")), std::logic_error);
}

}  // namespace
}  // namespace procam::cli
