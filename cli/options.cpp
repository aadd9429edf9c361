#include "options.h"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

namespace prime::cli {

namespace {

std::string format_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

// "train or val", "csv, parquet or both".
std::string alternatives(const std::vector<std::string>& items) {
  if (items.size() < 2) return join(items, "");
  return join(std::vector<std::string>(items.begin(), items.end() - 1), ", ") + " or " + items.back();
}

std::vector<std::string> split_on(const std::string& text, char separator) {
  std::vector<std::string> parts;
  for (std::size_t p = 0;;) {
    const std::size_t q = text.find(separator, p);
    parts.push_back(text.substr(p, q == std::string::npos ? std::string::npos : q - p));
    if (q == std::string::npos) return parts;
    p = q + 1;
  }
}

// The one number reader of the command line: the whole text, finite.
std::optional<double> to_real(const std::string& text) {
  double v = 0.0;
  const char* first = text.data();
  const char* last = first + text.size();
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (text.empty() || ec != std::errc() || ptr != last || !std::isfinite(v)) return std::nullopt;
  return v;
}

// A whole number, negative ones included (so that "-1" reads as outside the range, not as
// "not a number").
std::optional<double> to_whole(const std::string& text) {
  const char* first = text.data();
  const char* last = first + text.size();
  if (!text.empty() && text[0] == '-') {
    long long v = 0;
    const auto [ptr, ec] = std::from_chars(first, last, v);
    if (ec != std::errc() || ptr != last) return std::nullopt;
    return static_cast<double>(v);
  }
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (text.empty() || ec != std::errc() || ptr != last) return std::nullopt;
  return static_cast<double>(v);
}

std::string range_text(double min, double max) {
  if (std::isinf(min) && std::isinf(max)) return "";
  if (std::isinf(max)) return ">= " + format_number(min);
  if (std::isinf(min)) return "<= " + format_number(max);
  return "[" + format_number(min) + ", " + format_number(max) + "]";
}

std::optional<std::string> outside(double v, double min, double max) {
  if (v >= min && v <= max) return std::nullopt;
  return (std::isinf(min) || std::isinf(max) ? "expected " : "outside ") + range_text(min, max);
}

// What is wrong with `value` for `spec` (nothing when it is fine): the text after
// "--name value: " in every message.
std::optional<std::string> problem_with_param(const std::vector<ParamSpec>& specs, const std::string& assignment);

std::optional<std::string> problem_with(const OptionSpec& spec, const std::string& value) {
  switch (spec.kind) {
    case ValueKind::Flag:
    case ValueKind::Text:
      if (!spec.params.empty()) return problem_with_param(spec.params, value);
      return std::nullopt;
    case ValueKind::Count: {
      const auto v = to_whole(value);
      if (!v) return std::string("expected a whole number");
      return outside(*v, spec.min, spec.max);
    }
    case ValueKind::Number: {
      const auto v = to_real(value);
      if (!v) return std::string("expected a number");
      return outside(*v, spec.min, spec.max);
    }
    case ValueKind::Numbers: {
      for (const auto& word : spec.choices)
        if (value == word) return std::nullopt;
      const auto items = split_on(value, ',');
      const std::string what = spec.arity ? std::to_string(spec.arity) + " comma-separated numbers"
                                          : std::string("comma-separated numbers");
      const std::string expected =
          "expected " + (spec.choices.empty() ? what : alternatives(spec.choices) + " or " + what);
      if (spec.arity && items.size() != spec.arity) return expected;
      for (const auto& item : items) {
        const auto v = to_real(item);
        if (!v) return expected;
        if (auto p = outside(*v, spec.min, spec.max)) return item + " " + *p;
      }
      return std::nullopt;
    }
    case ValueKind::Extent: {
      const auto x = value.find('x');
      const std::string expected = "expected WxH, e.g. 1024x768";
      if (x == std::string::npos) return expected;
      for (const auto& side : {value.substr(0, x), value.substr(x + 1)}) {
        const auto v = to_whole(side);
        if (!v) return expected;
        if (*v < spec.min || *v > spec.max) return "each side must lie in " + range_text(spec.min, spec.max);
      }
      return std::nullopt;
    }
    case ValueKind::Choice:
      for (const auto& c : spec.choices)
        if (value == c) return std::nullopt;
      return "expected " + alternatives(spec.choices);
  }
  return std::nullopt;
}

std::optional<std::string> problem_with_param(const std::vector<ParamSpec>& specs, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) return std::string("expected NAME=VALUE, e.g. sampling.dt=0.2");
  const std::string name = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  const ParamSpec* spec = nullptr;
  for (const auto& s : specs)
    if (s.name == name) spec = &s;
  if (!spec) return "no tunable named '" + name + "' (`prime params` lists them)";
  if (spec->unit == "bool") {
    if (value == "true" || value == "false" || value == "0" || value == "1") return std::nullopt;
    return std::string("expected true, false, 0 or 1");
  }
  const auto v = spec->unit == "count" ? to_whole(value) : to_real(value);
  if (!v) return std::string(spec->unit == "count" ? "expected a whole number" : "expected a number");
  if (*v < spec->min || *v > spec->max)
    return "outside " + range_text(spec->min, spec->max) +
           (spec->unit.empty() || spec->unit == "1" || spec->unit == "count" ? "" : " " + spec->unit);
  return std::nullopt;
}

// The doc line --help prints: the declaration's doc and what the value must be.
std::string help_text(const OptionSpec& spec) {
  std::string expected;
  switch (spec.kind) {
    case ValueKind::Count:
      expected = "whole number " + std::string(std::isinf(spec.max) ? "" : "in ") + range_text(spec.min, spec.max);
      break;
    case ValueKind::Number: {
      const std::string range = range_text(spec.min, spec.max);
      expected = range.empty() ? "" : (std::isinf(spec.min) || std::isinf(spec.max) ? "" : "in ") + range;
      break;
    }
    case ValueKind::Numbers: {
      const std::string range = range_text(spec.min, spec.max);
      expected = range.empty() ? "" : "each in " + range;
      break;
    }
    case ValueKind::Extent:
      expected = "each side in " + range_text(spec.min, spec.max);
      break;
    default:
      break;
  }
  std::vector<std::string> notes;
  if (!spec.tunable.empty()) notes.push_back(spec.tunable);
  if (!expected.empty()) notes.push_back(expected);
  if (spec.required) notes.push_back("required");
  if (spec.repeatable) notes.push_back("repeatable");
  return notes.empty() ? spec.doc : spec.doc + "; " + join(notes, ", ");
}

// --help as the project writes it: lowercase labels, every command by its full name in
// `prime --help`, and `usage: prime <command> [options]`.
class HelpFormatter : public CLI::Formatter {
 public:
  HelpFormatter() {
    label("Usage", "usage");
    label("OPTIONS", "options");
    label("SUBCOMMAND", "<command>");
    label("SUBCOMMANDS", "<command>");
    label("REQUIRED", "");
    column_width(34);
  }

  // The usage line first, then what the command does.
  std::string make_usage(const CLI::App* app, std::string name) const override {
    const std::string usage = app->get_parent()
                                  ? CLI::Formatter::make_usage(app, name)
                                  : "usage: prime <command> [options]   (prime <command> --help for its options)\n";
    return usage + (app->get_description().empty() ? "" : "\n" + app->get_description() + "\n");
  }
  std::string make_description(const CLI::App*) const override { return ""; }

  std::string make_subcommands(const CLI::App* app, CLI::AppFormatMode mode) const override {
    if (subcommands_of(app).empty()) return "";
    std::ostringstream out;
    out << "\ncommands:\n";
    list_leaves(app, out);
    return out.str();
  }

 private:
  static std::vector<const CLI::App*> subcommands_of(const CLI::App* app) {
    return app->get_subcommands([](const CLI::App*) { return true; });
  }
  // "data ls": the subcommand names below the top app.
  static std::string full_name(const CLI::App* app) {
    std::string name = app->get_name();
    for (const CLI::App* p = app->get_parent(); p && p->get_parent(); p = p->get_parent()) name = p->get_name() + " " + name;
    return name;
  }
  void list_leaves(const CLI::App* app, std::ostringstream& out) const {
    for (const CLI::App* sub : subcommands_of(app)) {
      if (!subcommands_of(sub).empty()) {
        list_leaves(sub, out);
        continue;
      }
      const std::string name = full_name(sub);
      out << "  " << name << std::string(name.size() < 20 ? 20 - name.size() : 1, ' ') << sub->get_description() << "\n";
    }
  }
};

struct Leaf {
  const CommandSpec* spec = nullptr;
  CLI::App* app = nullptr;
  std::vector<CLI::Option*> options;  // one per spec option, in order
};

// The deepest subcommand the parse reached (nullptr when none) and its full name.
const CLI::App* chosen_app(const CLI::App& top, std::string& name) {
  const CLI::App* at = &top;
  for (;;) {
    const auto chosen = at->get_subcommands();
    if (chosen.empty()) return at == &top ? nullptr : at;
    at = chosen.front();
    name += (name.empty() ? "" : " ") + at->get_name();
  }
}

ParsedArgs collect(const Leaf& leaf) {
  ParsedArgs parsed;
  for (std::size_t i = 0; i < leaf.options.size(); ++i) {
    const OptionSpec& spec = leaf.spec->options[i];
    const CLI::Option* option = leaf.options[i];
    const bool is_flag = spec.value_name.empty();  // flag(), or the aggregate form {"name", "", "doc"}
    const std::size_t given = is_flag ? option->count() : option->results().size();
    if (given == 0) {
      if (spec.required) throw UsageError("missing required option --" + spec.name + " <" + spec.value_name + ">");
      continue;
    }
    if (given > 1 && !spec.repeatable) throw UsageError("--" + spec.name + ": given " + std::to_string(given) + " times, once at most");
    if (is_flag) parsed.values_[spec.name] = {"1"};
    else parsed.values_[spec.name] = option->results();
    if (!spec.tunable.empty()) parsed.tunables_given_.emplace_back(spec.name, spec.tunable);
  }
  return parsed;
}

// CLI11's wording in ours: "--limit: 1 required N missing" -> "--limit: needs a value N",
// "json was given a disallowed flag override" -> "--json: takes no value".
std::string usage_message(const CLI::ParseError& e, const Leaf* leaf) {
  const std::string what = e.what();
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && leaf) {
    std::string option = what.substr(0, what.find_first_of(": "));
    if (option.rfind("--", 0) != 0) option = "--" + option;
    if (what.find("flag override") != std::string::npos) return option + ": takes no value";
    for (const auto& spec : leaf->spec->options)
      if ("--" + spec.name == option) return option + ": needs a value " + spec.value_name;
  }
  return what;
}

}  // namespace

OptionSpec flag(std::string name, std::string doc) {
  OptionSpec o{std::move(name), "", std::move(doc)};
  o.kind = ValueKind::Flag;
  return o;
}

OptionSpec text(std::string name, std::string value_name, std::string doc) {
  return OptionSpec{std::move(name), std::move(value_name), std::move(doc)};
}

OptionSpec count(std::string name, std::string value_name, std::string doc, double min, double max) {
  OptionSpec o{std::move(name), std::move(value_name), std::move(doc)};
  o.kind = ValueKind::Count;
  o.min = min;
  o.max = max;
  return o;
}

OptionSpec number(std::string name, std::string value_name, std::string doc, double min, double max) {
  OptionSpec o = count(std::move(name), std::move(value_name), std::move(doc), min, max);
  o.kind = ValueKind::Number;
  return o;
}

OptionSpec numbers(std::string name, std::string value_name, std::string doc, double min, double max,
                   std::size_t arity, std::vector<std::string> words) {
  OptionSpec o = count(std::move(name), std::move(value_name), std::move(doc), min, max);
  o.kind = ValueKind::Numbers;
  o.arity = arity;
  o.choices = std::move(words);
  return o;
}

OptionSpec extent(std::string name, std::string doc, int max_side, std::string value_name) {
  OptionSpec o = count(std::move(name), std::move(value_name), std::move(doc), 1, max_side);
  o.kind = ValueKind::Extent;
  return o;
}

OptionSpec choice(std::string name, std::vector<std::string> choices, std::string doc) {
  OptionSpec o{std::move(name), join(choices, "|"), std::move(doc)};
  o.kind = ValueKind::Choice;
  o.choices = std::move(choices);
  return o;
}

OptionSpec tunable(std::string name, const ParamSpec& spec) {
  const bool whole = spec.unit == "count" || spec.unit == "bool";
  const bool unitless = spec.unit.empty() || spec.unit == "count" || spec.unit == "1";
  OptionSpec o = count(std::move(name), whole ? "N" : "X",
                       spec.doc + " (default " + format_number(spec.default_value) + (unitless ? "" : " " + spec.unit) + ")",
                       spec.min, spec.max);
  o.kind = whole ? ValueKind::Count : ValueKind::Number;
  o.tunable = spec.name;
  return o;
}

OptionSpec param_option(std::vector<ParamSpec> specs, std::string doc) {
  OptionSpec o{"param", "NAME=VALUE", std::move(doc), true};
  o.params = std::move(specs);
  return o;
}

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

// The values were checked against their declaration before the command ran; these read
// them with the same readers as the checks.
std::optional<std::uint64_t> ParsedArgs::get_count(const std::string& name) const {
  const auto text = get(name);
  if (!text) return std::nullopt;
  std::uint64_t v = 0;
  const auto [ptr, ec] = std::from_chars(text->data(), text->data() + text->size(), v);
  if (ec != std::errc() || ptr != text->data() + text->size())
    throw UsageError("--" + name + " " + *text + ": expected a whole number");
  return v;
}

std::uint64_t ParsedArgs::get_count(const std::string& name, std::uint64_t fallback) const {
  return get_count(name).value_or(fallback);
}

std::optional<double> ParsedArgs::get_number(const std::string& name) const {
  const auto text = get(name);
  if (!text) return std::nullopt;
  const auto v = to_real(*text);
  if (!v) throw UsageError("--" + name + " " + *text + ": expected a number");
  return v;
}

std::optional<std::vector<double>> ParsedArgs::get_numbers(const std::string& name) const {
  const auto text = get(name);
  if (!text) return std::nullopt;
  std::vector<double> out;
  for (const auto& item : split_on(*text, ',')) {
    const auto v = to_real(item);
    if (!v) throw UsageError("--" + name + " " + *text + ": expected comma-separated numbers");
    out.push_back(*v);
  }
  return out;
}

std::optional<std::pair<int, int>> ParsedArgs::get_extent(const std::string& name) const {
  const auto text = get(name);
  if (!text) return std::nullopt;
  const auto x = text->find('x');
  const auto w = to_whole(text->substr(0, x)), h = x == std::string::npos ? std::nullopt : to_whole(text->substr(x + 1));
  if (!w || !h) throw UsageError("--" + name + " " + *text + ": expected WxH, e.g. 1024x768");
  return std::pair<int, int>(static_cast<int>(*w), static_cast<int>(*h));
}

int run_command_line(const std::vector<CommandSpec>& commands, int argc, const char* const* argv,
                     const std::string& overview_footer) {
  CLI::App app("PRIME workbench: load driving scenes, generate and score trajectory candidates.", "prime");
  app.formatter(std::make_shared<HelpFormatter>());
  app.option_defaults()->group("options");
  app.set_help_flag("-h,--help", "show this help");
  // Unknown options and stray words are reported below, naming the command they were given to.
  app.allow_extras();
  app.footer(overview_footer);

  std::vector<Leaf> leaves;
  leaves.reserve(commands.size());
  for (const auto& command : commands) {
    CLI::App* parent = &app;
    const auto words = split_on(command.name, ' ');
    for (std::size_t w = 0; w + 1 < words.size(); ++w) {
      CLI::App* group = nullptr;
      for (CLI::App* sub : parent->get_subcommands([](const CLI::App*) { return true; }))
        if (sub->get_name() == words[w]) group = sub;
      if (!group) {
        group = parent->add_subcommand(words[w], "");
        group->footer("");
        group->get_help_ptr()->group("options");
      }
      parent = group;
    }
    Leaf leaf{&command, parent->add_subcommand(words.back(), command.summary), {}};
    // Commands that take --setting list the settings and their models too.
    bool takes_setting = false;
    for (const auto& spec : command.options) takes_setting = takes_setting || spec.name == "setting";
    leaf.app->footer(takes_setting ? overview_footer : "");
    leaf.app->get_help_ptr()->group("options");
    for (const auto& spec : command.options) {
      const std::string name = "--" + spec.name;
      CLI::Option* option = nullptr;
      if (spec.value_name.empty()) {
        option = leaf.app->add_flag(name)->description(help_text(spec))->disable_flag_override();
      } else {
        option = leaf.app->add_option(name)->description(help_text(spec))->type_name(spec.value_name);
        // Every occurrence is kept: collect() reports a repeated non-repeatable option.
        option->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
        option->check(CLI::Validator(
            [spec](std::string& value) -> std::string {
              if (const auto problem = problem_with(spec, value))
                throw UsageError("--" + spec.name + " " + value + ": " + *problem);
              return "";
            },
            ""));
      }
      leaf.options.push_back(option);
    }
    leaves.push_back(std::move(leaf));
  }
  // The group subcommands ("data", "experiment") describe their commands.
  for (CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    std::vector<std::string> names;
    for (const CLI::App* s : sub->get_subcommands([](const CLI::App*) { return true; }))
      names.push_back(sub->get_name() + " " + s->get_name());
    if (!names.empty()) sub->description(join(names, ", "));
  }

  const auto find_leaf = [&](const CLI::App* chosen) -> const Leaf* {
    for (const auto& leaf : leaves)
      if (leaf.app == chosen) return &leaf;
    return nullptr;
  };
  const auto print_overview = [&](std::ostream& out) {
    // The top-level help whatever was parsed: clear_parse-free, by formatting the top app.
    out << app.get_formatter()->make_help(&app, "prime", CLI::AppFormatMode::Normal);
  };

  if (argc <= 1) {
    print_overview(std::cout);
    return 2;
  }
  if (argc == 2 && std::string(argv[1]) == "help") {
    print_overview(std::cout);
    return 0;
  }
  std::string chosen_name;
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    const CLI::App* chosen = chosen_app(app, chosen_name);
    std::cerr << "prime" << (chosen_name.empty() ? "" : " " + chosen_name) << ": " << usage_message(e, find_leaf(chosen))
              << "\n";
    return 2;
  } catch (const UsageError& e) {  // a value failed its declaration's check
    chosen_app(app, chosen_name);
    std::cerr << "prime " << chosen_name << ": " << e.what() << "\n";
    return 2;
  }
  const CLI::App* chosen = chosen_app(app, chosen_name);
  const Leaf* leaf = find_leaf(chosen);
  if (!leaf && chosen && app.remaining(true).empty()) {  // "prime data": a group without its command
    std::cerr << "prime: '" << chosen_name << "' needs a command: " << chosen->get_description() << "\n";
    return 2;
  }
  if (!leaf) {
    std::string words = chosen_name;
    for (const auto& extra : app.remaining(true)) words += (words.empty() ? "" : " ") + extra;
    std::cerr << "prime: unknown command '" << words << "'\n\n";
    print_overview(std::cerr);
    return 2;
  }
  try {
    const auto extras = leaf->app->remaining();
    if (!extras.empty()) {
      const std::string& first = extras.front();
      if (first.rfind("-", 0) == 0)
        throw UsageError("unknown option " + first.substr(0, first.find('=')) + " for 'prime " + chosen_name +
                         "' (see --help)");
      throw UsageError("unexpected argument '" + first + "'");
    }
    return leaf->spec->run(collect(*leaf));
  } catch (const pipeline::InputError& e) {  // UsageError included
    std::cerr << "prime " << chosen_name << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "prime " << chosen_name << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace prime::cli
