// `ilnet models`: the backbones, where each comes from and whether it loads.
#include <cstdio>

#include "commands.hpp"
#include "ilnet/backbone.hpp"
#include "ilnet/error.hpp"

namespace ilnet::app {

Command add_models_command(CLI::App& app) {
  auto check = std::make_shared<bool>(false);
  app.add_flag("--check", *check, "Load each available model and print its geometry");
  auto models_dir = std::make_shared<std::string>();
  add_models_dir_option(app, *models_dir);
  return [check, models_dir] {
    int broken = 0;
    for (const auto& b : list_backbones(*models_dir)) {
      std::printf("%-12s %-10s %s\n             %s\n", b.name.c_str(), b.available ? "available" : "missing",
                  b.description.c_str(), b.source.c_str());
      if (!b.available || !*check) continue;
      try {
        const auto net = load_backbone(b.name, "", *models_dir);
        const auto& info = net->info();
        const cv::Size out = net->output_size({299, 299});
        std::printf("             stride %d, %d channels, receptive field %d, 299x299 -> %dx%d\n", info.stride,
                    info.channels, info.receptive_field, out.width, out.height);
      } catch (const Error& e) {
        std::printf("             cannot be loaded: %s\n", e.what());
        ++broken;
      }
    }
    return broken ? 1 : 0;
  };
}

}  // namespace ilnet::app
