// Every numeric option of every `uvdose` subcommand, found by walking the CLI11 app as main builds
// it (so an option added later is covered without touching this test): each carries the one
// finite-and-in-range check (common/number_option.hpp) and refuses nan, inf and 1e999 with a
// message naming it, before any command runs.
#include <gtest/gtest.h>

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "common/number_option.hpp"

namespace uvdose::cli {
namespace {

// An option that takes a number, and the command line that reaches it.
struct NumericOption {
  std::vector<std::string> subcommands;  // "campaign", "run"
  std::string name;                      // "--jobs", or a positional's name
  bool positional = false;
  int positionals_before = 0;            // placeholders given ahead of a positional
  bool has_check = false;
  std::string label() const {
    std::string s = "uvdose";
    for (const auto& c : subcommands) s += " " + c;
    return s + " " + name;
  }
};

bool takes_number(CLI::Option* o) {
  if (o->get_type_size() == 0) return false;  // a flag
  const std::string type = o->get_type_name();
  for (const char* prefix : {"FLOAT", "INT", "UINT", "NUMBER"})
    if (type.rfind(prefix, 0) == 0) return true;
  return false;
}

bool has_finite_check(CLI::Option* o) {
  try {
    o->get_validator(kFiniteNumberCheck);
    return true;
  } catch (const CLI::OptionNotFound&) {
    return false;
  }
}

void collect(CLI::App* app, std::vector<std::string> path, std::vector<NumericOption>& out) {
  int positionals = 0;
  for (CLI::Option* o : app->get_options()) {
    const bool positional = !o->nonpositional();
    const bool checked = has_finite_check(o);
    if (takes_number(o) || checked) {
      NumericOption n;
      n.subcommands = path;
      n.positional = positional;
      n.positionals_before = positionals;
      n.has_check = checked;
      n.name = positional ? o->get_name() : (o->get_lnames().empty() ? "-" + o->get_snames().front() : "--" + o->get_lnames().front());
      out.push_back(n);
    }
    if (positional) ++positionals;
  }
  for (CLI::App* sub : app->get_subcommands([](CLI::App*) { return true; })) {
    if (sub->get_name().empty()) continue;  // an option group, not a command
    auto sub_path = path;
    sub_path.push_back(sub->get_name());
    collect(sub, sub_path, out);
  }
}

std::vector<NumericOption> every_numeric_option() {
  CLI::App app;
  Runner run;
  register_commands(app, run);
  std::vector<NumericOption> out;
  collect(&app, {}, out);
  return out;
}

// Parses `uvdose <subcommands> <option> <value>` as main does; the error's message, or empty
// when the command line was accepted (a missing required option is not the refusal sought).
struct Outcome {
  bool refused_value = false;
  std::string message;
};
Outcome parse_with(const NumericOption& n, const std::string& value) {
  CLI::App app;
  app.require_subcommand(1);
  Runner run;
  register_commands(app, run);
  std::vector<std::string> args{"uvdose"};
  args.insert(args.end(), n.subcommands.begin(), n.subcommands.end());
  if (n.positional) {
    for (int i = 0; i < n.positionals_before; ++i) args.push_back("placeholder");
    args.push_back("--");  // so that "-inf" is a value, not an option
  } else {
    args.push_back(n.name);
  }
  args.push_back(value);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  try {
    app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ValidationError& e) {
    return {true, e.what()};
  } catch (const CLI::ConversionError& e) {
    return {true, e.what()};
  } catch (const CLI::ParseError& e) {
    return {false, e.what()};
  }
  return {false, "accepted"};
}

TEST(NumericOptions, TheWalkFindsTheOptionsOfEverySubcommand) {
  const auto options = every_numeric_option();
  auto found = [&](const std::string& label) {
    for (const auto& n : options)
      if (n.label() == label) return true;
    return false;
  };
  // The six, and one of each kind elsewhere (integers, unsigned seeds, nested commands,
  // the archive options expose/ registers).
  for (const char* label : {"uvdose simulate-minutes --cloudiness", "uvdose simulate-minutes --albedo",
                            "uvdose simulate-minutes --ozone-du", "uvdose simulate-minutes --lat",
                            "uvdose simulate-minutes --lon", "uvdose simulate-minutes --elevation",
                            "uvdose simulate-minutes --days", "uvdose simulate-minutes --seed", "uvdose sun --delta-t",
                            "uvdose campaign run --jobs", "uvdose import --max-step", "uvdose expose --max-step",
                            "uvdose mannequin --height-m", "uvdose poll --count"})
    EXPECT_TRUE(found(label)) << label;
  EXPECT_GT(options.size(), 40u);
}

TEST(NumericOptions, EveryNumericOptionGoesThroughTheOneFiniteCheck) {
  for (const auto& n : every_numeric_option()) EXPECT_TRUE(n.has_check) << n.label() << " lacks finite_in (common/number_option.hpp)";
}

TEST(NumericOptions, EveryNumericOptionRefusesNanInfinityAndOverflowNamingItself) {
  for (const auto& n : every_numeric_option()) {
    for (const char* bad : {"nan", "-nan", "NaN", "inf", "-inf", "infinity", "1e999", "-1e999"}) {
      const Outcome o = parse_with(n, bad);
      EXPECT_TRUE(o.refused_value) << n.label() << " " << bad << ": " << o.message;
      if (!n.positional) {
        EXPECT_NE(o.message.find(n.name), std::string::npos) << n.label() << " " << bad << ": " << o.message;
      }
      EXPECT_NE(o.message.find("finite"), std::string::npos) << n.label() << " " << bad << ": " << o.message;
    }
  }
}

TEST(NumericOptions, InRangeValuesPassAndOutOfRangeOnesNameTheRange) {
  NumericOption cloudiness{{"simulate-minutes"}, "--cloudiness"};
  EXPECT_FALSE(parse_with(cloudiness, "0.5").refused_value);  // then --out is missing: another error
  const Outcome high = parse_with(cloudiness, "1.5");
  EXPECT_TRUE(high.refused_value);
  EXPECT_NE(high.message.find("--cloudiness: 1.5 is outside [0, 1]"), std::string::npos) << high.message;
  const Outcome word = parse_with(cloudiness, "cloudy");
  EXPECT_TRUE(word.refused_value);
  EXPECT_NE(word.message.find("'cloudy' is not a number"), std::string::npos) << word.message;
}

// Seeds are whole 64-bit numbers read exactly: 2^64 - 1 is a seed, 2^64 is not (through a double
// it rounded to the bound and was taken, then clamped), nor is a fraction or a negative number.
TEST(NumericOptions, SeedsAreWholeSixtyFourBitNumbersReadExactly) {
  for (const NumericOption& seed : {NumericOption{{"expose"}, "--uncertainty-seed"}, NumericOption{{"simulate-instrument"}, "--seed"},
                                    NumericOption{{"simulate-minutes"}, "--seed"}}) {
    EXPECT_FALSE(parse_with(seed, "18446744073709551615").refused_value) << seed.label();
    EXPECT_FALSE(parse_with(seed, "0").refused_value) << seed.label();
    const Outcome over = parse_with(seed, "18446744073709551616");
    EXPECT_TRUE(over.refused_value) << seed.label();
    EXPECT_NE(over.message.find("is outside [0, 18446744073709551615]"), std::string::npos) << over.message;
    for (const char* bad : {"2.5", "-1", "1e3", "0x10"}) {
      const Outcome o = parse_with(seed, bad);
      EXPECT_TRUE(o.refused_value) << seed.label() << " " << bad;
      EXPECT_NE(o.message.find(seed.name), std::string::npos) << o.message;
    }
  }
}

}  // namespace
}  // namespace uvdose::cli
