#pragma once
// Declared command-line options: each subcommand lists its options once, and the same list
// drives parsing, error messages and --help.
#include "pipeline/input_error.h"

#include <functional>
#include <map>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace prime::cli {

// A command line that cannot run as given. The pipeline's InputError (a field of the
// request at fault) is one too: main exits 2 for both.
class UsageError : public pipeline::InputError {
 public:
  explicit UsageError(const std::string& what) : pipeline::InputError("", what) {}
};

struct OptionSpec {
  std::string name;        // without the leading dashes
  std::string value_name;  // empty for a switch
  std::string doc;
  bool repeatable = false;
};

class ParsedArgs {
 public:
  bool has(const std::string& name) const { return values_.count(name) > 0; }
  std::optional<std::string> get(const std::string& name) const;
  std::string require(const std::string& name) const;  // UsageError when absent
  std::vector<std::string> all(const std::string& name) const;
  std::map<std::string, std::vector<std::string>> values_;
};

struct CommandSpec {
  std::string name;     // "data ls"
  std::string summary;  // one line for `prime --help`
  std::vector<OptionSpec> options;
  std::function<int(const ParsedArgs&)> run;
};

// Accepts --name value, --name=value and switches; throws UsageError for unknown options,
// missing values and repeated non-repeatable options.
ParsedArgs parse_args(const CommandSpec& spec, const std::vector<std::string>& args);
void print_help(const CommandSpec& spec, std::ostream& out);

}  // namespace prime::cli
