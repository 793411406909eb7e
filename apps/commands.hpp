#pragma once
// The `ilnet` subcommands. Each registers its options on the CLI11 app and
// returns the callback that runs it (exit code).
#include <functional>

#include <CLI/CLI.hpp>

namespace ilnet::app {

using Command = std::function<int()>;

Command add_track_command(CLI::App& app);
Command add_demo_command(CLI::App& app);
Command add_score_command(CLI::App& app);
Command add_eval_command(CLI::App& app);
Command add_trackers_command(CLI::App& app);
Command add_models_command(CLI::App& app);

// --threads N, defaulting to the CPUs in the process's affinity mask.
void add_threads_option(CLI::App& app, int& threads);
// Checks a --threads value (clear error below 1) and sizes OpenCV's pool to it.
void use_threads(int threads);

// Splits "a,b,c" into its parts. Throws ilnet::Error naming `option` for an
// empty part or a part given twice.
std::vector<std::string> split_list(const std::string& text, const std::string& option);

// Validators with a plain message (CLI11's number checks print a range of
// 300-digit bounds and let "-1" wrap into an unsigned option).
CLI::Validator non_negative_integer();
CLI::Validator positive_integer();

}  // namespace ilnet::app
