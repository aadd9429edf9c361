// prime: the PRIME workbench command line. `prime --help` lists the subcommands; parsing,
// checks and help come from each command's declared options (options.h, on CLI11).
#include "commands.h"
#include "model_args.h"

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

}  // namespace

int main(int argc, char** argv) {
  return prime::cli::run_command_line(all_commands(), argc, argv, prime::cli::settings_help());
}
