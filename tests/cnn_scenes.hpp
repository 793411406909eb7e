#pragma once
// Synthetic scenes and helpers of the CNN trackers' end-to-end tests
// (test_cnn_trackers.cpp, test_ilnet_behaviour.cpp).
#include <cstdint>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ilnet/tracker.hpp"
#include "test_util.hpp"

namespace ilnet::test {

inline std::vector<TrackResult> run(Tracker& t, const SyntheticScene& scene, int frames) {
  std::vector<TrackResult> out;
  t.init(scene.frame(0), scene.box(0));
  for (int i = 1; i < frames; ++i) out.push_back(t.update(scene.frame(i)));
  return out;
}

// Seconds the tracker spent storing training samples so far.
inline double training_seconds(const Tracker& t) {
  const auto times = t.diagnostics()->stage_times();
  const auto it = times.find(stage::kTrainingData);
  return it == times.end() ? 0.0 : it->second;
}

inline SyntheticScene scene_for_cnn() {
  SyntheticScene s;
  s.width = 240, s.height = 180, s.start = {80, 60, 40, 48}, s.dx = 3, s.dy = 1.5, s.frames = 12;
  return s;
}

// A synthetic scene's background alone (its object one pixel), 640x360.
inline cv::Mat wide_background() {
  SyntheticScene scene;
  scene.width = 640, scene.height = 360;
  scene.start = {0, 0, 1, 1};
  return scene.frame(0);
}

// A 40x48 random texture (the same every call) inside a 2 px border of `border`.
inline cv::Mat textured_object(const cv::Scalar& border) {
  cv::Mat object(48, 40, CV_8UC3);
  cv::RNG rng(11);
  rng.fill(object, cv::RNG::UNIFORM, 0, 255);
  cv::rectangle(object, {2, 2, object.cols - 4, object.rows - 4}, border, 2);
  return object;
}

// MDNet_N with fewer samples and iterations than the paper's: the same code,
// faster tests (every sample and candidate is a forward).
inline MdnetParams light_mdnet_params() {
  MdnetParams p;
  p.init_positives = 50, p.init_negatives = 200, p.candidates = 32, p.init_iterations = 15;
  p.update_positives = 20, p.update_negatives = 50;
  return p;
}

// ILNET parameters with fewer first-frame samples, iterations and maps, for
// tests whose point is not the defaults' tracking (as
// TrackerOptions::params): tests/light_ilnet.params, which the Python tests
// read too. Throws if the file is missing or a line is not name=value.
inline std::map<std::string, std::string> light_ilnet_params() {
  static const std::map<std::string, std::string> params = [] {
    const std::string path = std::string(ILNET_SOURCE_DIR) + "/tests/light_ilnet.params";
    std::ifstream in(path);
    if (!in) throw std::runtime_error(path + ": cannot read");
    std::map<std::string, std::string> p;
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      const auto eq = line.find('=');
      if (eq == std::string::npos || eq == 0) throw std::runtime_error(path + ": expected name=value, got '" + line + "'");
      p[line.substr(0, eq)] = line.substr(eq + 1);
    }
    return p;
  }();
  return params;
}

// TrackerOptions for ILNET with light_ilnet_params() and this seed.
inline TrackerOptions light_ilnet_options(std::uint64_t seed) {
  TrackerOptions o{seed};
  o.params = light_ilnet_params();
  return o;
}

}  // namespace ilnet::test
