#pragma once
// The `ilnet` subcommands. Each registers its options on the CLI11 app and
// returns the callback that runs it (exit code).
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

namespace ilnet::app {

using Command = std::function<int()>;

Command add_track_command(CLI::App& app);
Command add_demo_command(CLI::App& app);
Command add_score_command(CLI::App& app);
Command add_eval_command(CLI::App& app);
Command add_trackers_command(CLI::App& app);
Command add_models_command(CLI::App& app);

// --threads: "auto" (the default: up to the CPUs in the process's affinity
// mask, fewer while other tasks compete for them) or a fixed N >= 1.
struct ThreadSetting {
  std::string text = "auto";
  int threads = 0;        // the most (auto) or the fixed count; set by use_threads()
  bool adaptive = false;  // set by use_threads()
};
void add_threads_option(CLI::App& app, ThreadSetting& setting);
// Parses the setting (a clear error for anything but "auto" or N >= 1) and
// sizes OpenCV's pool to its most threads.
void use_threads(ThreadSetting& setting);

// "NAME=VALUE" as (NAME, VALUE). Throws ilnet::Error naming `option` and the
// expected `form` ("NAME=DIR") for a spec without '=' or with an empty side.
std::pair<std::string, std::string> split_assignment(const std::string& spec, const std::string& option,
                                                     const std::string& form);

// --models-dir DIR: the CNN trackers' models folder (TrackerOptions::models_dir),
// by default $ILNET_MODELS when set, else the library's default_models_dir().
void add_models_dir_option(CLI::App& app, std::string& dir);

// --param NAME=VALUE (repeatable): tracker parameters (TrackerOptions::params).
void add_param_option(CLI::App& app, std::vector<std::string>& specs);
// The NAME=VALUE specs as a map. Throws ilnet::Error for a spec without '=',
// an empty name or value, or a name given twice.
std::map<std::string, std::string> parse_params(const std::vector<std::string>& specs);

// Splits "a,b,c" into its parts. Throws ilnet::Error naming `option` for an
// empty part or a part given twice.
std::vector<std::string> split_list(const std::string& text, const std::string& option);

// Decimal digits only (no sign, no hex, no exponent), within 64 bits.
std::optional<unsigned long long> whole_number(const std::string& text);

// Validators with a plain message (CLI11's number checks print a range of
// 300-digit bounds and let "-1" wrap into an unsigned option).
CLI::Validator non_negative_integer();
// Frames given as "2,40-60" (1-based): inclusive ranges, in the order given;
// empty text: none. Throws ilnet::Error naming `option` on anything else.
std::vector<std::pair<std::size_t, std::size_t>> parse_frame_list(const std::string& text, const std::string& option);
CLI::Validator positive_integer();

}  // namespace ilnet::app
