// The TFLite import (ImageNet MobileNetV1 in ../shared): our float graph on the
// oneDNN engine against an integer re-implementation of TFLite's quantised
// kernels on real photographs: the same top-5 ImageNet classes.
#include <algorithm>
#include <filesystem>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "ilnet/backbone.hpp"
#include "ilnet/error.hpp"
#include "model_util.hpp"
#include "nn/engine.hpp"
#include "nn/models.hpp"
#include "tflite_reference.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

namespace {

fs::path coral_dir() { return shared_dir() / "models" / "coral-mobilenet-v1"; }

std::vector<int> top5(const std::vector<float>& logits) {
  std::vector<int> idx(logits.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::partial_sort(idx.begin(), idx.begin() + 5, idx.end(), [&](int a, int b) { return logits[a] > logits[b]; });
  idx.resize(5);
  return idx;
}

}  // namespace

TEST(TfliteImport, MobileNetV1Top5MatchesQuantisedReference) {
  ILNET_REQUIRE_SHARED();
  const fs::path trunk_file = coral_dir() / "mobilenet_v1_1.0_224_quant_embedding_extractor.tflite";
  const fs::path head_file = coral_dir() / "mobilenet_quant_v1_224_head_layers.tflite";
  const auto trunk = nn::import_tflite(trunk_file, {"AvgPool_1a"});
  const auto head = nn::import_tflite(head_file, {"Conv2d_1c_1x1"});
  nn::Engine trunk_engine(trunk.graph), head_engine(head.graph);
  QuantizedTflite trunk_ref(trunk_file.string()), head_ref(head_file.string());

  auto images = sample_images();
  for (const char* f : {"data/otb/Couple/img/0001.jpg", "data/otb/DragonBaby/img/0001.jpg"}) {
    cv::Mat m = cv::imread((shared_dir() / f).string());
    if (!m.empty()) images.push_back(m);
  }
  ASSERT_GE(images.size(), 3u);
  for (const auto& img : images) {
    cv::Mat rgb;
    cv::resize(img, rgb, {224, 224}, 0, 0, cv::INTER_AREA);
    cv::cvtColor(rgb, rgb, cv::COLOR_BGR2RGB);
    std::vector<int> q(rgb.data, rgb.data + 224 * 224 * 3);
    nn::Tensor x({1, 224, 224, 3});
    for (std::size_t i = 0; i < q.size(); ++i) x.data[i] = (q[i] - 128) / 128.f;

    const nn::Tensor embedding = trunk_engine.forward(x, trunk.outputs)[0];
    const nn::Tensor logits = head_engine.forward(embedding, head.outputs)[0];
    ASSERT_EQ(logits.data.size(), 1001u);
    const std::vector<float> ours(logits.data.begin(), logits.data.end());

    // The reference head reads the reference trunk's uint8 output as is (the
    // two files share that tensor's quantisation).
    int last = -1;
    const std::vector<float> ref = head_ref.run(trunk_ref.run_quantised(q, last));

    const auto a = top5(ours), b = top5(ref);
    if (std::getenv("ILNET_PRINT_TOP5")) std::printf("ours %d %d %d %d %d / ref %d %d %d %d %d\n", a[0], a[1], a[2], a[3], a[4], b[0], b[1], b[2], b[3], b[4]);
    // Quantised logits tie; a class is "in the reference top 5" when its logit
    // reaches the reference's 5th-best value.
    const float fifth = ref[b[4]];
    for (int c : a) EXPECT_GE(ref[c], fifth) << "class " << c << " of our top 5 is not in the reference top 5";
    EXPECT_EQ(ref[a[0]], ref[b[0]]) << "top-1 differs";
  }
}

TEST(TfliteImport, TruncatedOrForeignFilesAreErrors) {
  ILNET_REQUIRE_SHARED();
  TempDir dir;
  const std::string bytes = read_file(coral_dir() / "mobilenet_v1_1.0_224_quant_embedding_extractor.tflite");
  for (std::size_t keep : {std::size_t(16), std::size_t(1000), bytes.size() / 2}) {
    write_file(dir / "cut.tflite", bytes.substr(0, keep));
    const std::string msg = error_of([&] { nn::import_tflite(dir / "cut.tflite", {"Conv2d_11_pointwise"}); });
    EXPECT_NE(msg.find("cut.tflite"), std::string::npos) << keep << ": " << msg;
  }
  write_file(dir / "foreign.tflite", "not a flatbuffer at all, just text");
  EXPECT_NE(error_of([&] { nn::import_tflite(dir / "foreign.tflite", {"x"}); }).find("not a TFLite model"),
            std::string::npos);
}

namespace {

fs::path tflite_corpus(const std::string& name) {
  return fs::path(ILNET_SOURCE_DIR) / "tests/fuzz/corpus/fuzz_tflite" / name;
}

}  // namespace

// The made-up flatbuffers of the fuzz corpus (tests/fuzz/make_seeds.py): no
// model from ../shared needed.
TEST(TfliteImport, MadeUpModelsImportAndInferShapes) {
  const auto block = nn::import_tflite(tflite_corpus("mobile_block.tflite"), {"out"});
  EXPECT_EQ(block.graph.infer_shapes({1, 8, 8, 3}, block.outputs[0])[block.outputs[0]], (nn::Shape{1, 1, 1, 2}));
  const auto pool = nn::import_tflite(tflite_corpus("pool_add.tflite"), {"out"});
  EXPECT_EQ(pool.graph.infer_shapes({1, 6, 6, 2}, pool.outputs[0])[pool.outputs[0]], (nn::Shape{1, 3, 3, 2}));
}

// Flatbuffers that crashed the importer or got past it (kept in the fuzz
// corpus): each must now be one ilnet::Error line naming the file.
TEST(TfliteImport, CorruptGraphsAreErrorsNamingTheFile) {
  const std::pair<const char*, const char*> cases[] = {
      {"regression-input-without-shape.tflite", "input tensor input has no channel dimension"},  // was UB
      {"regression-conv-weights-3d.tflite", "net/conv/weights is not 4-D"},  // was std::out_of_range
      {"regression-tensor-index.tflite", "tensor index 99 of 11"},           // was std::out_of_range
      {"regression-pool-stride-zero.tflite", "window or stride of 0"},       // was a division by zero later
      {"regression-negative-dims.tflite", "has a dimension -1"},             // was a conv with -1 rows
  };
  for (const auto& [name, what] : cases) {
    const fs::path file = tflite_corpus(name);
    std::string msg;
    try {
      nn::import_tflite(file, {"out"});
    } catch (const Error& e) {
      msg = e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": not an ilnet::Error: " << e.what();
      continue;
    }
    EXPECT_EQ(msg.rfind(file.string() + ": ", 0), 0u) << name << ": " << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << name << ": " << msg;
  }
}
