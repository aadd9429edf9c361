#pragma once
// Each file in cli/ contributes its subcommands here; main.cpp lists them for --help.
#include "options.h"

#include <vector>

namespace prime::cli {

std::vector<CommandSpec> data_commands();   // data ls, data show
std::vector<CommandSpec> params_commands(); // params
std::vector<CommandSpec> generate_commands(); // generate
std::vector<CommandSpec> synth_commands();    // synth
std::vector<CommandSpec> render_commands();   // render
std::vector<CommandSpec> train_commands();    // train
std::vector<CommandSpec> predict_commands();  // predict
std::vector<CommandSpec> serve_commands();    // serve
std::vector<CommandSpec> eval_commands();     // eval
std::vector<CommandSpec> experiment_commands();  // experiment tracking, experiment ablation

}  // namespace prime::cli
