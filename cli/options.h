#pragma once
// Declared command-line options on CLI11: each subcommand lists its options once, and that
// list drives parsing, type and range checks, error messages and the generated --help.
//
// How a command declares an option (the one way; cli/README.md has the same recipe):
//   text("model", "PATH", "model file")                 -> args.get("model")      optional<string>
//   flag("json", "print one JSON document")             -> args.has("json")
//   count("workers", "N", "worker threads", 1, 64)      -> args.get_count("workers", 2)
//   number("mpp", "M", "metres per pixel", 0)            -> args.get_number("mpp")  optional<double>
//   choice("split", {"train", "val"}, "part of the split") -> args.get("split")
//   tunable("epochs", "train.epochs")  (param_args.h)   -> applied by params_from_args
//   numbers(...) and extent(...) below; .needed() marks a required one, .repeated() one
//   that may be given more than once (args.all(name)).
// Values are checked before the command runs, and every bad value reads the same way:
// `--k 0: outside [1, 100]`, `--limit x: expected a whole number`; a command body never
// converts option text itself. The aggregate form {"name", "VALUE", "doc"} still compiles
// (a text option; {"name", "", "doc"} a flag): convert it to the typed form above.
#include "params/param_spec.h"
#include "pipeline/input_error.h"

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace prime::cli {

// A command line that cannot run as given. The pipeline's InputError (a field of the
// request at fault) is one too: main exits 2 for both.
class UsageError : public pipeline::InputError {
 public:
  explicit UsageError(const std::string& what) : pipeline::InputError("", what) {}
};

enum class ValueKind {
  Flag,     // a switch, no value
  Text,     // any text (paths, ids, lists the command splits itself)
  Count,    // a whole number in [min, max]
  Number,   // a finite real number in [min, max]
  Numbers,  // comma-separated numbers, each in [min, max]; `arity` of them when arity > 0
  Extent,   // WxH, each side a whole number in [min, max]
  Choice,   // one of `choices`
};

struct OptionSpec {
  std::string name;        // without the leading dashes
  std::string value_name;  // empty for a switch
  std::string doc;
  bool repeatable = false;
  ValueKind kind = ValueKind::Text;  // Flag when value_name is empty
  double min = 0.0, max = 0.0;
  std::vector<std::string> choices{};  // Choice; for Numbers, words accepted instead (e.g. "auto")
  std::size_t arity = 0;             // Numbers
  bool required = false;
  std::string tunable{};             // a shortcut for this declared tunable (tunable())
  std::vector<ParamSpec> params{};   // --param NAME=VALUE checked against these (param_option())

  OptionSpec needed() && {
    required = true;
    return std::move(*this);
  }
  OptionSpec repeated() && {
    repeatable = true;
    return std::move(*this);
  }
};

constexpr double kUnbounded = std::numeric_limits<double>::infinity();

OptionSpec flag(std::string name, std::string doc);
OptionSpec text(std::string name, std::string value_name, std::string doc);
OptionSpec count(std::string name, std::string value_name, std::string doc, double min = 0, double max = kUnbounded);
OptionSpec number(std::string name, std::string value_name, std::string doc, double min = -kUnbounded,
                  double max = kUnbounded);
OptionSpec numbers(std::string name, std::string value_name, std::string doc, double min = -kUnbounded,
                   double max = kUnbounded, std::size_t arity = 0, std::vector<std::string> words = {});
OptionSpec extent(std::string name, std::string doc, int max_side, std::string value_name = "WxH");
OptionSpec choice(std::string name, std::vector<std::string> choices, std::string doc);
// --NAME VALUE as a shortcut for --param TUNABLE=VALUE: its type, range, default and doc
// come from the tunable's declaration (ParamBinding); params_from_args applies it last.
OptionSpec tunable(std::string name, const ParamSpec& spec);
// --param NAME=VALUE, repeatable, each checked against `specs` (name, number, range).
OptionSpec param_option(std::vector<ParamSpec> specs, std::string doc);

// What the user gave, after every check passed.
class ParsedArgs {
 public:
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::optional<std::string> get(const std::string& name) const;
  std::string require(const std::string& name) const;  // UsageError when absent
  std::vector<std::string> all(const std::string& name) const;
  // Typed values of options declared count / number / numbers / extent.
  std::optional<std::uint64_t> get_count(const std::string& name) const;
  std::uint64_t get_count(const std::string& name, std::uint64_t fallback) const;
  std::optional<double> get_number(const std::string& name) const;
  std::optional<std::vector<double>> get_numbers(const std::string& name) const;
  std::optional<std::pair<int, int>> get_extent(const std::string& name) const;
  // The tunable shortcuts given (option name, tunable name), in declaration order.
  const std::vector<std::pair<std::string, std::string>>& tunables_given() const { return tunables_given_; }

  // Option name -> the values given (a switch holds "1"), as typed on the command line.
  std::map<std::string, std::vector<std::string>> values_;
  std::vector<std::pair<std::string, std::string>> tunables_given_;
};

struct CommandSpec {
  std::string name;     // "data ls"
  std::string summary;  // one line for `prime --help`
  std::vector<OptionSpec> options;
  std::function<int(const ParsedArgs&)> run;
};

// Parses argv with CLI11 (subcommands from the command names, one option per declaration),
// prints --help (per command, and `prime --help` with `overview_footer` below the command
// list), runs the chosen command and returns the exit status: 0 help, 2 usage errors
// (message naming the option), 1 other errors.
int run_command_line(const std::vector<CommandSpec>& commands, int argc, const char* const* argv,
                     const std::string& overview_footer);

}  // namespace prime::cli
