#pragma once
// Each subcommand lives in its own cmd_NAME.cpp and registers itself on the root app.
// A subcommand's callback throws trussseg::InputError for bad input; main() turns that into one
// line on stderr and exit code 2.
#include <CLI/CLI.hpp>

#include "cli_options.hpp"

namespace trussseg::cli {

void add_info_command(CLI::App& app);      // cmd_info.cpp
void add_truss_command(CLI::App& app);     // cmd_truss.cpp
void add_simulate_command(CLI::App& app);  // cmd_simulate.cpp
void add_render_command(CLI::App& app);    // cmd_render.cpp
void add_segment_command(CLI::App& app);   // cmd_segment.cpp
void add_evaluate_command(CLI::App& app);  // cmd_evaluate.cpp
void add_tune_command(CLI::App& app);      // cmd_tune.cpp
void add_train_command(CLI::App& app);     // cmd_train.cpp
void add_verify_command(CLI::App& app);    // cmd_verify.cpp
void add_faces_command(CLI::App& app);     // cmd_faces.cpp
void add_map_command(CLI::App& app);       // cmd_map.cpp
void add_report_command(CLI::App& app);    // cmd_report.cpp

}  // namespace trussseg::cli
