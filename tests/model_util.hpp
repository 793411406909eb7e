#pragma once
// Helpers for the model tests: real sample images, the fetched models and the
// tfjs reference runner.
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "nn/graph.hpp"
#include "test_util.hpp"

namespace ilnet::test {

// Real photographs from Debian's opencv-doc (installed by setup).
inline std::vector<cv::Mat> sample_images() {
  std::vector<cv::Mat> out;
  for (const char* f : {"baboon.jpg", "fruits.jpg", "butterfly.jpg", "building.jpg"}) {
    cv::Mat m = cv::imread(std::string("/usr/share/doc/opencv-doc/examples/data/") + f, cv::IMREAD_COLOR);
    if (!m.empty()) out.push_back(m);
  }
  return out;
}

inline fs::path models_dir() { return fs::path(ILNET_SOURCE_DIR) / "models"; }

#define ILNET_REQUIRE_MODEL(dir)                                                                   \
  do {                                                                                             \
    if (!fs::exists(::ilnet::test::models_dir() / dir / "model.json"))                              \
      GTEST_SKIP() << "models/" << dir << " is absent (scripts/fetch_models.sh fetches it)";         \
  } while (0)

inline bool tfjs_reference_available() {
  return fs::exists(fs::path(ILNET_SOURCE_DIR) / "tests/reference/node_modules/@tensorflow/tfjs") &&
         std::system("node --version >/dev/null 2>&1") == 0;
}

#define ILNET_REQUIRE_TFJS()                                                                         \
  do {                                                                                               \
    if (!::ilnet::test::tfjs_reference_available())                                                  \
      GTEST_SKIP() << "node or tests/reference/node_modules is absent (scripts/setup.sh installs them)"; \
  } while (0)

// Runs the graph model with TensorFlow.js (CPU backend) on `input` and returns
// the named nodes' outputs (NHWC, or N x C for 2-D outputs).
inline std::vector<nn::Tensor> tfjs_reference(const fs::path& model_json, const nn::Tensor& input,
                                              const std::vector<std::string>& nodes) {
  TempDir dir;
  {
    std::ofstream out(dir / "input.bin", std::ios::binary);
    out.write(reinterpret_cast<const char*>(input.data.data()), std::streamsize(input.data.size() * sizeof(float)));
  }
  std::string cmd = "node '" + (fs::path(ILNET_SOURCE_DIR) / "tests/reference/tfjs_reference.js").string() + "' '" +
                    model_json.string() + "' '" + (dir / "input.bin").string() + "' " +
                    std::to_string(input.shape.n) + " " + std::to_string(input.shape.h) + " " +
                    std::to_string(input.shape.w) + " " + std::to_string(input.shape.c) + " '" +
                    (dir / "out").string() + "'";
  for (const auto& n : nodes) cmd += " '" + n + "'";
  cmd += " > '" + (dir / "log.txt").string() + "' 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    ADD_FAILURE() << "tfjs reference failed: " << read_file(dir / "log.txt");
    return {};
  }
  std::vector<nn::Tensor> outs;
  std::istringstream lines(read_file(dir / "log.txt"));
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] != '{') continue;
    const auto j = nlohmann::json::parse(line);
    const auto shape = j.at("shape").get<std::vector<int>>();
    nn::Shape s = shape.size() == 4 ? nn::Shape{shape[0], shape[1], shape[2], shape[3]}
                                    : nn::Shape{shape[0], 1, 1, shape.back()};
    nn::Tensor t(s);
    std::ifstream in(dir / ("out" + std::to_string(outs.size()) + ".bin"), std::ios::binary);
    in.read(reinterpret_cast<char*>(t.data.data()), std::streamsize(t.data.size() * sizeof(float)));
    outs.push_back(std::move(t));
  }
  return outs;
}

// max |a - b| / max |b|
inline double relative_error(const nn::Tensor& a, const nn::Tensor& b) {
  EXPECT_EQ(a.data.size(), b.data.size());
  if (a.data.size() != b.data.size()) return 1e9;
  double scale = 1e-12, err = 0;
  for (std::size_t i = 0; i < a.data.size(); ++i) {
    scale = std::max(scale, double(std::abs(b.data[i])));
    err = std::max(err, double(std::abs(a.data[i] - b.data[i])));
  }
  return err / scale;
}

}  // namespace ilnet::test
