// Imported networks end to end against independent references, and their
// geometry against forwarded inputs.
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "ilnet/backbone.hpp"
#include "ilnet/error.hpp"
#include "model_util.hpp"
#include "nn/engine.hpp"
#include "nn/models.hpp"
#include "nn/reference.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

namespace {

nn::Tensor image_tensor(const cv::Mat& bgr, cv::Size size, float scale) {
  cv::Mat resized;
  cv::resize(bgr, resized, size, 0, 0, cv::INTER_AREA);
  nn::Tensor t({1, size.height, size.width, 3});
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      for (int c = 0; c < 3; ++c) t.at(0, y, x, c) = resized.at<cv::Vec3b>(y, x)[2 - c] * scale;
  return t;
}

}  // namespace

// nsfwjs's whole graph, classifier included: the same 5 probabilities.
TEST(TfjsImport, NsfwjsClassifierMatchesTfjs) {
  ILNET_REQUIRE_MODEL("mobilenet_v2_nsfwjs");
  ILNET_REQUIRE_TFJS();
  const fs::path model = models_dir() / "mobilenet_v2_nsfwjs" / "model.json";
  const auto imported = nn::import_tfjs(model, {"prediction/Softmax", "MobilenetV2/expanded_conv_12/add"});
  nn::Engine engine(imported.graph);
  const auto images = sample_images();
  ASSERT_GE(images.size(), 2u);
  for (const auto& img : images) {
    const nn::Tensor x = image_tensor(img, {224, 224}, 1.f / 255.f);
    const auto ours = engine.forward(x, imported.outputs);
    const auto ref = tfjs_reference(model, x, {"prediction/Softmax", "MobilenetV2/expanded_conv_12/add"});
    ASSERT_EQ(ref.size(), 2u);
    ASSERT_EQ(ours[0].data.size(), 5u);
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(ours[0].data[k], ref[1 - 1].data[k], 1e-3) << "class " << k;
    EXPECT_EQ(ours[1].shape, (nn::Shape{1, 14, 14, 136}));
    EXPECT_LT(relative_error(ours[1], ref[1]), 1e-3);
  }
}

// The CenterNet MobileNetV3 trunk: the same tap activations, at the tracker's
// input sizes (odd sizes exercise TensorFlow's asymmetric SAME padding).
TEST(TfjsImport, CenternetTrunkMatchesTfjs) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  ILNET_REQUIRE_TFJS();
  const fs::path model = models_dir() / "mobilenet_v3_centernet" / "model.json";
  const std::vector<std::string> taps = {"tower_0/MobilenetV3/expanded_conv_11/add",
                                         "tower_0/MobilenetV3/expanded_conv_5/add",
                                         "tower_0/MobilenetV3/expanded_conv_9/add"};
  const auto imported = nn::import_tfjs(model, taps);
  nn::Engine engine(imported.graph);
  const auto images = sample_images();
  ASSERT_GE(images.size(), 2u);
  for (const cv::Size size : {cv::Size(299, 299), cv::Size(139, 139)}) {
    const nn::Tensor x = image_tensor(images[0], size, 1.f);
    const auto ours = engine.forward(x, imported.outputs);
    const auto ref = tfjs_reference(model, x, taps);
    ASSERT_EQ(ref.size(), 3u);
    EXPECT_EQ(ours[0].shape, ref[0].shape);
    EXPECT_EQ(ours[0].shape.c, 88);
    EXPECT_EQ(ours[1].shape.c, 32);
    EXPECT_EQ(ours[2].shape.c, 64);
    for (int t = 0; t < 3; ++t) EXPECT_LT(relative_error(ours[t], ref[t]), 1e-3) << size << " " << taps[t];
  }
}

TEST(TfjsImport, RecognisesHardSwishAndFoldsActivations) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  const auto imported = nn::import_tfjs(models_dir() / "mobilenet_v3_centernet" / "model.json",
                                        {"tower_0/MobilenetV3/expanded_conv_11/add"});
  int hard_swish = 0, unfused = 0, muls = 0;
  for (const auto& n : imported.graph.nodes()) {
    if (n.kind == nn::OpKind::kConv && n.conv.activation == nn::Activation::kHardSwish) ++hard_swish;
    if (n.kind == nn::OpKind::kActivation) ++unfused;
    if (n.kind == nn::OpKind::kMul) ++muls;
  }
  EXPECT_GT(hard_swish, 5);
  EXPECT_EQ(unfused, 0);
  EXPECT_GT(muls, 3);  // squeeze-excite channel scaling
}

TEST(TfjsImport, MissingOrCorruptFilesAreErrors) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  TempDir dir;
  const fs::path src = models_dir() / "mobilenet_v3_centernet";
  EXPECT_NE(error_of([&] { nn::import_tfjs(dir / "model.json", {"x"}); }).find("no such model file"),
            std::string::npos);
  write_file(dir / "model.json", "{ not json");
  EXPECT_NE(error_of([&] { nn::import_tfjs(dir / "model.json", {"x"}); }).find("model.json: invalid JSON"),
            std::string::npos);
  fs::copy_file(src / "model.json", dir / "model.json", fs::copy_options::overwrite_existing);
  EXPECT_NE(error_of([&] { nn::import_tfjs(dir / "model.json", {"x"}); }).find("centernet.bin: weight shard is missing"),
            std::string::npos);
  write_file(dir / "centernet.bin", read_file(src / "centernet.bin").substr(0, 100000));
  EXPECT_NE(error_of([&] { nn::import_tfjs(dir / "model.json", {"x"}); }).find("truncated"), std::string::npos);
  fs::copy_file(src / "centernet.bin", dir / "centernet.bin", fs::copy_options::overwrite_existing);
  EXPECT_NE(error_of([&] { nn::import_tfjs(dir / "model.json", {"no/such/node"}); }).find("no node ending in"),
            std::string::npos);
}

TEST(Backbones, FactoryListsAndNamesTheUnknown) {
  const auto list = list_backbones();
  ASSERT_GE(list.size(), 3u);
  EXPECT_NE(error_of([] { load_backbone("nosuch"); }).find("unknown backbone 'nosuch'"), std::string::npos);
  TempDir dir;
  write_file(dir / "bad.mat", "this is not a mat file");
  EXPECT_NE(error_of([&] { load_backbone("vggm", (dir / "bad.mat").string()); }).find("bad.mat"), std::string::npos);
  EXPECT_NE(error_of([&] { load_backbone("vggm", (dir / "none.mat").string()); }).find("no such model file"),
            std::string::npos);
}

// ncnn's Net / Extractor split: backbones made from one Model compute the
// same maps, and the model lives as long as the last of them.
TEST(Backbones, BackbonesOfOneModelShareItAndComputeTheSame) {
  std::shared_ptr<const Model> model = nn::make_vggm(nn::random_vggm_weights(9), "random");
  auto a = model->new_backbone(), b = model->new_backbone();
  cv::Mat img(139, 139, CV_8UC3);
  cv::randu(img, 0, 255);
  EXPECT_EQ(a->forward({img})[0].data, b->forward({img})[0].data);
  EXPECT_EQ(a->info().name, model->info().name);
  std::weak_ptr<const Model> weak = model;
  model.reset();
  EXPECT_FALSE(weak.expired()) << "a backbone must keep its model alive";
  EXPECT_EQ(a->forward({img})[0].data, b->forward({img})[0].data);
  a.reset();
  b.reset();
  EXPECT_TRUE(weak.expired());
}

// Moving the input by one stride moves the map by one cell, and cell_center
// says where each cell looks (valid-padding VGG-M: exactly).
TEST(Geometry, VggmShapesCentresAndShifts) {
  auto vggm = nn::make_vggm(nn::random_vggm_weights(5), "random")->new_graph_backbone();
  EXPECT_EQ(vggm->info().receptive_field, 75);
  EXPECT_EQ(vggm->info().channels, 512);
  EXPECT_EQ(vggm->output_size({107, 107}), cv::Size(3, 3));
  EXPECT_EQ(vggm->output_size({139, 139}), cv::Size(5, 5));
  EXPECT_EQ(vggm->output_size({299, 299}), cv::Size(15, 15));
  for (int i : {0, 1, 2}) EXPECT_DOUBLE_EQ(vggm->cell_center(i, i, {107, 107}).x, 37 + 16 * i);
  EXPECT_DOUBLE_EQ(vggm->cell_center(1, 1, {107, 107}).y, 53);  // the patch centre

  cv::Mat big(180, 180, CV_8UC3);
  cv::randu(big, 0, 255);
  const cv::Mat a = big(cv::Rect(0, 0, 139, 139)).clone(), b = big(cv::Rect(16, 32, 139, 139)).clone();
  const auto fa = vggm->forward({a})[0], fb = vggm->forward({b})[0];
  // b is a moved by one cell right and two down: fb(r, c) == fa(r + 2, c + 1).
  double max_diff = 0, max_abs = 0;
  for (int r = 0; r + 2 < 5; ++r)
    for (int c = 0; c + 1 < 5; ++c)
      for (int k = 0; k < fa.channels; ++k) {
        max_diff = std::max(max_diff, double(std::abs(fb.cell(r, c)[k] - fa.cell(r + 2, c + 1)[k])));
        max_abs = std::max(max_abs, double(std::abs(fa.cell(r + 2, c + 1)[k])));
      }
  EXPECT_LT(max_diff, 1e-4 * max_abs);
}

// Same-padding nets: the receptive field of an interior cell, found by
// perturbing input pixels of a linear toy net, is centred on cell_center.
TEST(Geometry, SamePaddingCentreIsTheReceptiveFieldMiddle) {
  nn::Graph g;
  auto conv = [&](int k, int s, bool same) {
    nn::ConvParams p;
    p.window.kh = p.window.kw = k, p.window.sh = p.window.sw = s, p.window.same = same;
    p.cin = p.cout = g.nodes().empty() ? 3 : 2;
    if (g.nodes().size() == 1) p.cin = 3;
    p.weights.assign(std::size_t(p.cout) * p.cin * k * k, 1.f);
    return p;
  };
  int x = g.add_input("in", 3);
  x = g.add_conv("c1", x, conv(3, 2, true));
  x = g.add_conv("c2", x, conv(3, 2, true));
  nn::Window pool;
  pool.kh = pool.kw = 2, pool.sh = pool.sw = 2, pool.same = true;
  x = g.add_avg_pool("p", x, pool);
  x = g.add_conv("c3", x, conv(3, 1, true));
  const nn::Shape in{1, 1, 61, 3};
  nn::Engine engine(g);
  nn::Tensor zero(in);
  const nn::Tensor base = engine.forward(zero, {x})[0];
  const int col = 2;  // an interior cell of the 8-wide output
  int first = -1, last = -1;
  for (int px = 0; px < in.w; ++px) {
    nn::Tensor probe(in);
    probe.at(0, 0, px, 0) = 1.f;
    const nn::Tensor out = engine.forward(probe, {x})[0];
    if (std::abs(out.at(0, 0, col, 0) - base.at(0, 0, col, 0)) > 1e-6) {
      if (first < 0) first = px;
      last = px;
    }
  }
  ASSERT_GE(first, 0);
  EXPECT_DOUBLE_EQ(nn::input_position(g, x, in, col, false), (first + last) / 2.0);
  EXPECT_EQ(nn::receptive_field(g, x, in, false), last - first + 1);
}

// Same-padding trunks: moving the input by one stride moves interior cells by
// one cell (up to border effects), and cell_center steps by the stride.
TEST(Geometry, MobileNetShiftMovesTheMapByOneCell) {
  ILNET_REQUIRE_MODEL("mobilenet_v3_centernet");
  auto net = load_backbone("mobilenetv3");
  EXPECT_EQ(net->info().channels, 64 + 88);  // expanded_conv_9 and expanded_conv_11
  const cv::Mat photo = sample_images().at(0);
  cv::Mat big;
  cv::resize(photo, big, {331, 331});
  const cv::Mat a = big(cv::Rect(0, 0, 299, 299)).clone(), b = big(cv::Rect(16, 16, 299, 299)).clone();
  const auto fa = net->forward({a})[0], fb = net->forward({b})[0];
  const cv::Point2d c0 = net->cell_center(0, 0, {299, 299}), c1 = net->cell_center(1, 1, {299, 299});
  EXPECT_DOUBLE_EQ(c1.x - c0.x, 16.0);
  EXPECT_NEAR(net->cell_center(9, 9, {299, 299}).x, 149.0, 8.0);  // the middle cell looks at the middle
  auto distance = [&](int dr, int dc) {  // mean |fb(r, c) - fa(r + dr, c + dc)| over interior cells
    double sum = 0;
    int n = 0;
    for (int r = 4; r < 14; ++r)
      for (int c = 4; c < 14; ++c, ++n)
        for (int k = 0; k < fa.channels; ++k) sum += std::abs(fb.cell(r, c)[k] - fa.cell(r + dr, c + dc)[k]);
    return sum / n;
  };
  const double aligned = distance(1, 1), unaligned = distance(0, 0), wrong_way = distance(-1, -1);
  EXPECT_LT(aligned, 0.5 * unaligned);
  EXPECT_LT(aligned, 0.5 * wrong_way);
}

namespace {

// A committed fuzz input for tfjs: model.json, a line "--shard--", then the
// bytes of weights.bin. Written into `dir`; returns model.json.
fs::path write_tfjs_case(const fs::path& dir, const std::string& corpus_name) {
  const std::string all = read_file(fs::path(ILNET_SOURCE_DIR) / "tests/fuzz/corpus/fuzz_tfjs" / corpus_name);
  const std::string sep = "\n--shard--\n";
  const auto at = all.find(sep);
  write_file(dir / "model.json", all.substr(0, at));
  std::ofstream(dir / "weights.bin", std::ios::binary) << (at == std::string::npos ? "" : all.substr(at + sep.size()));
  return dir / "model.json";
}

}  // namespace

TEST(TfjsImport, MadeUpModelsImportAndInferShapes) {
  TempDir dir;
  const auto block = nn::import_tfjs(write_tfjs_case(dir.path(), "mobile_block"), {"out"});
  const auto shapes = block.graph.infer_shapes({1, 16, 16, 3}, block.outputs[0]);
  EXPECT_EQ(shapes[block.outputs[0]], (nn::Shape{1, 1, 1, 5}));
  const auto plain = nn::import_tfjs(write_tfjs_case(dir.path(), "plain_conv"), {"out"});
  EXPECT_EQ(plain.graph.infer_shapes({1, 9, 9, 3}, plain.outputs[0])[plain.outputs[0]], (nn::Shape{1, 4, 4, 2}));
}

// Inputs that crashed the importer or got past it (kept in the fuzz corpus):
// each must now be one ilnet::Error line naming the model file.
TEST(TfjsImport, CorruptGraphsAreErrorsNamingTheFile) {
  const std::pair<const char*, const char*> cases[] = {
      {"regression-node-without-name", "node without a string name"},     // was json::out_of_range
      {"regression-shape-product-wraps", "shards end before weight 'w'"},  // was a write far past the weights
      {"regression-cycle", "has a cycle"},                                  // was a stack overflow
      {"regression-stride-zero", "window or stride 0"},                     // was a division by zero later
      {"regression-stride-not-a-number", "holds \"x\", not an integer"},      // was std::invalid_argument
      {"regression-scale-beyond-float", "beyond float range"},              // were infinite weights
      {"regression-missing-input", "has 1 inputs, needs more"},            // was std::out_of_range
  };
  for (const auto& [name, what] : cases) {
    TempDir dir;
    const fs::path model = write_tfjs_case(dir.path(), name);
    std::string msg;
    try {
      nn::import_tfjs(model, {"out"});
    } catch (const Error& e) {
      msg = e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << name << ": not an ilnet::Error: " << e.what();
      continue;
    }
    EXPECT_EQ(msg.rfind(model.string() + ": ", 0), 0u) << name << ": " << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << name << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << name << ": " << msg;
  }
}

TEST(TfjsImport, ShardsMustLieBesideTheModel) {
  TempDir dir;
  const fs::path model = write_tfjs_case(dir / "m", "plain_conv");
  fs::rename(dir / "m" / "weights.bin", dir / "outside.bin");
  std::string json = read_file(model);
  for (const std::string& bad : std::vector<std::string>{"../outside.bin", (dir / "outside.bin").string(), "/dev/zero"}) {
    std::string changed = json;
    changed.replace(changed.find("\"weights.bin\""), 13, "\"" + bad + "\"");
    write_file(model, changed);
    const std::string msg = error_of([&] { nn::import_tfjs(model, {"out"}); });
    EXPECT_NE(msg.find("must be a file name beside model.json"), std::string::npos) << bad << ": " << msg;
  }
}

TEST(TfjsImport, DeepChainsAreBoundedNotAStackOverflow) {
  auto chain = [](int length) {
    nlohmann::json nodes = nlohmann::json::array();
    nodes.push_back({{"name", "n0"}, {"op", "Placeholder"}});
    for (int i = 1; i <= length; ++i)
      nodes.push_back({{"name", i == length ? "out" : "n" + std::to_string(i)}, {"op", "Identity"},
                       {"input", {"n" + std::to_string(i - 1)}}});
    return nlohmann::json{{"modelTopology", {{"node", nodes}}}, {"weightsManifest", nlohmann::json::array()}}.dump();
  };
  TempDir dir;
  write_file(dir / "model.json", chain(1999));  // 2000 nodes deep: the limit
  EXPECT_NO_THROW(nn::import_tfjs(dir / "model.json", {"out"}));
  write_file(dir / "model.json", chain(100000));
  EXPECT_NE(error_of([&] { nn::import_tfjs(dir / "model.json", {"out"}); }).find("deeper than 2000"), std::string::npos);
}

// .mat files that made libmatio ask for gigabytes or got past the reader (kept
// in the fuzz corpus): each must now be one ilnet::Error line naming the file.
TEST(MatConvNetImport, CorruptFilesAreErrorsNotHugeAllocations) {
  const std::pair<const char*, const char*> cases[] = {
      {"found-oom-1.mat", "corrupt .mat file"},  // libmatio asked for 1.4 GB
      {"found-oom-2.mat", "corrupt .mat file"},
      {"regression-huge-dims.mat", "corrupt .mat file: an array whose data does not match its dimensions"},  // 40 GB
      {"regression-double-beyond-float.mat", "layer conv1 weights hold a value beyond float range"},
  };
  for (const auto& [name, what] : cases) {
    const fs::path file = fs::path(ILNET_SOURCE_DIR) / "tests/fuzz/corpus/fuzz_matconvnet" / name;
    const std::string msg = error_of([&] { nn::read_matconvnet_vggm(file); });
    EXPECT_EQ(msg.rfind(file.string() + ": ", 0), 0u) << name << ": " << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << name << ": " << msg;
  }
  // The made-up VGG-M of the corpus (zero weights, 10 KB compressed) reads.
  const auto w = nn::read_matconvnet_vggm(fs::path(ILNET_SOURCE_DIR) /
                                          "tests/fuzz/corpus/fuzz_matconvnet/vggm_zero_weights.mat");
  EXPECT_EQ(w.conv3.weights.size(), 512u * 256 * 3 * 3);
}

TEST(TfjsImport, DeeplyNestedValuesAndControlCharactersStayOneLine) {
  TempDir dir;
  const int depth = 200000;
  write_file(dir / "model.json", R"({"modelTopology":{"node":[]},"weightsManifest":[{"paths":[)" +
                                     std::string(depth, '[') + std::string(depth, ']') + R"(],"weights":[]}]})");
  EXPECT_NE(error_of([&] { nn::import_tfjs(dir / "model.json", {"out"}); }).find("paths must be strings, got a list"),
            std::string::npos);
  write_file(dir / "model.json", R"({"modelTopology":{"node":[{"name":"in","op":"Placeholder"},)"
                                 R"({"name":"out","op":"Evil\nOp","input":["in"]}]},"weightsManifest":[]})");
  const std::string msg = error_of([&] { nn::import_tfjs(dir / "model.json", {"out"}); });
  EXPECT_NE(msg.find("op Evil?Op is not supported"), std::string::npos) << msg;
}
