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

// Splits "a,b,c" into its non-empty parts.
std::vector<std::string> split_list(const std::string& text);

}  // namespace ilnet::app
