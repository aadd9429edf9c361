// prime: the PRIME workbench command line. `prime --help` lists the subcommands.
#include "commands.h"
#include "model_args.h"

#include <iostream>
#include <string>
#include <vector>

namespace {

std::vector<prime::cli::CommandSpec> all_commands() {
  std::vector<prime::cli::CommandSpec> all;
  for (auto group : {prime::cli::data_commands(), prime::cli::params_commands(), prime::cli::generate_commands(),
                      prime::cli::synth_commands(), prime::cli::render_commands(), prime::cli::train_commands(),
                      prime::cli::predict_commands(), prime::cli::serve_commands(), prime::cli::eval_commands(),
                      prime::cli::experiment_commands()})
    all.insert(all.end(), group.begin(), group.end());
  return all;
}

void print_overview(const std::vector<prime::cli::CommandSpec>& commands, std::ostream& out) {
  out << "usage: prime <command> [options]   (prime <command> --help for its options)\n\n"
         "PRIME workbench: load driving scenes, generate and score trajectory candidates.\n\n"
         "commands:\n";
  for (const auto& c : commands) {
    out << "  " << c.name << std::string(c.name.size() < 14 ? 14 - c.name.size() : 1, ' ')
        << c.summary << "\n";
  }
  out << "\n" << prime::cli::settings_help();
}

}  // namespace

int main(int argc, char** argv) {
  const auto commands = all_commands();
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_overview(commands, std::cout);
    return args.empty() ? 2 : 0;
  }
  // Longest match first, so "data ls" wins over a hypothetical "data".
  const prime::cli::CommandSpec* chosen = nullptr;
  std::size_t used = 0;
  for (const auto& c : commands) {
    std::vector<std::string> words;
    for (std::size_t p = 0, q; p <= c.name.size(); p = q + 1) {
      q = c.name.find(' ', p);
      if (q == std::string::npos) q = c.name.size();
      words.push_back(c.name.substr(p, q - p));
    }
    if (words.size() > args.size() || words.size() <= used) continue;
    if (std::equal(words.begin(), words.end(), args.begin())) {
      chosen = &c;
      used = words.size();
    }
  }
  if (!chosen) {
    std::cerr << "prime: unknown command '" << args[0] << "'\n\n";
    print_overview(commands, std::cerr);
    return 2;
  }
  const std::vector<std::string> rest(args.begin() + static_cast<long>(used), args.end());
  for (const auto& a : rest) {
    if (a == "--help" || a == "-h") {
      prime::cli::print_help(*chosen, std::cout);
      return 0;
    }
  }
  try {
    const auto parsed = prime::cli::parse_args(*chosen, rest);
    return chosen->run(parsed);
  } catch (const prime::pipeline::InputError& e) {  // UsageError included
    std::cerr << "prime " << chosen->name << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "prime " << chosen->name << ": error: " << e.what() << "\n";
    return 1;
  }
}
