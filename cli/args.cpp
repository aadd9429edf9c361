#include "args.h"

#include <iomanip>

namespace prime::cli {

std::optional<std::string> ParsedArgs::get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end() || it->second.empty()) return std::nullopt;
  return it->second.back();
}

std::string ParsedArgs::require(const std::string& name) const {
  auto v = get(name);
  if (!v) throw UsageError("missing required option --" + name);
  return *v;
}

std::vector<std::string> ParsedArgs::all(const std::string& name) const {
  const auto it = values_.find(name);
  return it == values_.end() ? std::vector<std::string>{} : it->second;
}

ParsedArgs parse_args(const CommandSpec& spec, const std::vector<std::string>& args) {
  ParsedArgs parsed;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + a + "'");
    std::string name = a.substr(2);
    std::optional<std::string> inline_value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const OptionSpec* opt = nullptr;
    for (const auto& o : spec.options)
      if (o.name == name) opt = &o;
    if (!opt) throw UsageError("unknown option --" + name + " for 'prime " + spec.name + "' (see --help)");
    if (!opt->repeatable && parsed.has(name)) throw UsageError("option --" + name + " given twice");
    if (opt->value_name.empty()) {
      if (inline_value) throw UsageError("option --" + name + " takes no value");
      parsed.values_[name].push_back("1");
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= args.size()) throw UsageError("option --" + name + " needs a value <" + opt->value_name + ">");
      inline_value = args[++i];
    }
    parsed.values_[name].push_back(*inline_value);
  }
  return parsed;
}

void print_help(const CommandSpec& spec, std::ostream& out) {
  out << "usage: prime " << spec.name << " [options]\n\n" << spec.summary << "\n\noptions:\n";
  for (const auto& o : spec.options) {
    std::string left = "--" + o.name + (o.value_name.empty() ? "" : " <" + o.value_name + ">");
    out << "  " << std::left << std::setw(30) << left << " " << o.doc
        << (o.repeatable ? " (repeatable)" : "") << "\n";
  }
  out << "  " << std::left << std::setw(30) << "--help" << " show this help\n";
}

}  // namespace prime::cli
