// ilnet: command-line front end of the ilnet tracking library.
#include <cerrno>
#include <csignal>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

extern "C" {
#include <libavutil/log.h>
}
#include <opencv2/core/utils/logger.hpp>

#include "commands.hpp"
#include "ilnet/error.hpp"

int main(int argc, char** argv) {
  using namespace ilnet::app;
  // OpenCV's warnings (backend probing and the like) are not ours to show.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  // Nor FFmpeg's complaints about a file that is not a video: our one-line
  // error says it. (OpenCV resets the level when it first opens a video, so
  // the messages are dropped in a callback of our own.)
  av_log_set_level(AV_LOG_QUIET);
  av_log_set_callback([](void*, int, const char*, va_list) {});
  // A closed pipe or a file-size limit is a write error to report (with the
  // stats written), not a silent death.
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"ilnet: fast CNN-based single-object tracking (ILNET) and OTB evaluation"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "ilnet 0.1.0");
  std::map<CLI::App*, Command> commands;
  std::vector<std::string> command_names;
  auto add = [&](Command (*make)(CLI::App&), const char* name, const char* help) {
    CLI::App* sub = app.add_subcommand(name, help);
    commands[sub] = make(*sub);
    command_names.push_back(name);
  };
  add(add_track_command, "track", "Track one object through a sequence, image folder, video or camera");
  add(add_demo_command, "demo", "Track a pedestrian in OpenCV's vtest.avi (the embedded default job)");
  add(add_score_command, "score", "Score result files against ground truth as the OTB toolkit does");
  add(add_eval_command, "eval", "Run trackers over a dataset, score them and plot the results");
  add(add_trackers_command, "trackers", "List the trackers the factory can build");
  add(add_models_command, "models", "List the CNN backbones and where each one's weights come from");
  // CLI11 would only say that a subcommand is required.
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const auto& name : command_names) {
      known = known || name == argv[1];
      names += (names.empty() ? "" : ", ") + name;
    }
    if (!known) {
      std::fprintf(stderr, "ilnet: error: unknown command '%s' (commands: %s)\n", argv[1], names.c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "ilnet: error: %s (see --help)\n", e.what());
    return 2;
  }
  try {
    int code = 0;
    for (auto* sub : app.get_subcommands()) code = commands.at(sub)();
    // A full or closed standard output is an error too (printf does not say so).
    if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
      std::fprintf(stderr, "ilnet: error: standard output: write failed: %s\n", std::strerror(errno));
      return 1;
    }
    return code;
  } catch (const ilnet::Error& e) {
    std::fprintf(stderr, "ilnet: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ilnet: internal error: %s\n", e.what());
    return 3;
  }
  return 0;
}
