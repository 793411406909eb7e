// VGG-M: the MatConvNet reader on a .mat the test writes in MatConvNet's
// layout, and the architecture on seeded random weights.
#include <filesystem>
#include <matio.h>

#include <random>

#include "ilnet/error.hpp"
#include "model_util.hpp"
#include "nn/models.hpp"
#include "nn/reference.hpp"
#include "opencv_vggm.hpp"

namespace fs = std::filesystem;

using namespace ilnet;
using namespace ilnet::test;

namespace {

matvar_t* char_var(const std::string& s) {
  std::size_t dims[2] = {1, s.size()};
  return Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, dims, const_cast<char*>(s.data()), 0);
}

struct MatLayer {
  std::string name, type;
  int k = 0, cin = 0, cout = 0;
};

// Column-major W(y, x, ci, co) value for the test: unique and recoverable.
float marker(int y, int x, int ci, int co) { return 0.001f * (y + 7 * x) + 0.01f * ci - 0.02f * co; }

void write_simplenn(const fs::path& file, const std::vector<MatLayer>& layers, bool old_fields = false) {
  mat_t* mat = Mat_CreateVer(file.c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(mat, nullptr);
  std::size_t cell_dims[2] = {1, layers.size()};
  matvar_t* cell = Mat_VarCreate("layers", MAT_C_CELL, MAT_T_CELL, 2, cell_dims, nullptr, 0);
  for (std::size_t i = 0; i < layers.size(); ++i) {
    const MatLayer& l = layers[i];
    const char* fields[] = {"name", "type", "weights", "filters", "biases"};
    std::size_t one[2] = {1, 1};
    matvar_t* s = Mat_VarCreateStruct(nullptr, 2, one, fields, 5);
    Mat_VarSetStructFieldByName(s, "name", 0, char_var(l.name));
    Mat_VarSetStructFieldByName(s, "type", 0, char_var(l.type));
    if (l.type == "conv") {
      std::vector<float> w(std::size_t(l.k) * l.k * l.cin * l.cout), b(l.cout);
      for (int co = 0; co < l.cout; ++co)
        for (int ci = 0; ci < l.cin; ++ci)
          for (int x = 0; x < l.k; ++x)
            for (int y = 0; y < l.k; ++y) w[y + l.k * (x + l.k * (ci + std::size_t(l.cin) * co))] = marker(y, x, ci, co);
      for (int co = 0; co < l.cout; ++co) b[co] = 0.5f * co;
      std::size_t wd[4] = {std::size_t(l.k), std::size_t(l.k), std::size_t(l.cin), std::size_t(l.cout)};
      std::size_t bd[2] = {std::size_t(l.cout), 1};
      matvar_t* wv = Mat_VarCreate(nullptr, MAT_C_SINGLE, MAT_T_SINGLE, 4, wd, w.data(), 0);
      matvar_t* bv = Mat_VarCreate(nullptr, MAT_C_SINGLE, MAT_T_SINGLE, 2, bd, b.data(), 0);
      if (old_fields) {
        Mat_VarSetStructFieldByName(s, "filters", 0, wv);
        Mat_VarSetStructFieldByName(s, "biases", 0, bv);
      } else {
        std::size_t two[2] = {1, 2};
        matvar_t* wc = Mat_VarCreate(nullptr, MAT_C_CELL, MAT_T_CELL, 2, two, nullptr, 0);
        Mat_VarSetCell(wc, 0, wv);
        Mat_VarSetCell(wc, 1, bv);
        Mat_VarSetStructFieldByName(s, "weights", 0, wc);
      }
    }
    Mat_VarSetCell(cell, int(i), s);
  }
  Mat_VarWrite(mat, cell, MAT_COMPRESSION_NONE);
  Mat_VarFree(cell);
  Mat_Close(mat);
}

const std::vector<MatLayer> kVggm = {{"conv1", "conv", 7, 3, 96}, {"relu1", "relu"}, {"norm1", "lrn"},
                                     {"pool1", "pool"},           {"conv2", "conv", 5, 96, 256},
                                     {"relu2", "relu"},           {"norm2", "lrn"},  {"pool2", "pool"},
                                     {"conv3", "conv", 3, 256, 512}, {"relu3", "relu"}};

}  // namespace

TEST(MatConvNet, ReadsSimpleNnLayoutIntoOihw) {
  TempDir dir;
  for (bool old_fields : {false, true}) {
    write_simplenn(dir / "vggm.mat", kVggm, old_fields);
    const nn::VggmWeights w = nn::read_matconvnet_vggm(dir / "vggm.mat");
    ASSERT_EQ(w.conv2.weights.size(), 256u * 96 * 5 * 5);
    // OIHW [co][ci][y][x] holds MatConvNet's W(y, x, ci, co).
    for (auto [co, ci, y, x] : {std::array<int, 4>{0, 0, 0, 0}, {3, 2, 1, 0}, {255, 95, 4, 3}, {17, 40, 2, 4}})
      EXPECT_FLOAT_EQ(w.conv2.weights[((std::size_t(co) * 96 + ci) * 5 + y) * 5 + x], marker(y, x, ci, co));
    EXPECT_FLOAT_EQ(w.conv3.bias[10], 5.f);
    EXPECT_EQ(w.conv1.weights.size(), 96u * 3 * 7 * 7);
  }
}

TEST(MatConvNet, WrongShapesAndFilesAreErrors) {
  TempDir dir;
  auto bad = kVggm;
  bad[4].k = 3;  // conv2 3x3 instead of 5x5
  write_simplenn(dir / "bad.mat", bad);
  EXPECT_NE(error_of([&] { nn::read_matconvnet_vggm(dir / "bad.mat"); }).find("conv2 weights are 3x3x96x256"),
            std::string::npos);
  write_simplenn(dir / "two.mat", {kVggm[0], kVggm[4]});
  EXPECT_NE(error_of([&] { nn::read_matconvnet_vggm(dir / "two.mat"); }).find("fewer than three conv layers"),
            std::string::npos);
  write_file(dir / "junk.mat", std::string(300, 'x'));
  EXPECT_NE(error_of([&] { nn::read_matconvnet_vggm(dir / "junk.mat"); }).find("junk.mat"), std::string::npos);
}

// The whole trunk on the engine equals the naive reference (random weights).
TEST(Vggm, EngineMatchesReferenceAndLoadsFromMat) {
  TempDir dir;
  write_simplenn(dir / "vggm.mat", kVggm);
  auto net = load_backbone("vggm", (dir / "vggm.mat").string());
  EXPECT_EQ(net->info().channels, 512);
  EXPECT_TRUE(net->info().valid_padding);
  auto random = nn::make_vggm(nn::random_vggm_weights(3), "random")->new_graph_backbone();
  cv::Mat a(107, 107, CV_8UC3), b(107, 107, CV_8UC3);
  cv::randu(a, 0, 255);
  cv::randu(b, 0, 255);
  const auto maps = random->forward({a, b});
  ASSERT_EQ(maps.size(), 2u);
  EXPECT_EQ(maps[0].height, 3);
  const nn::Tensor x = random->to_input({a, b});
  const int tap = random->graph().find("conv3");
  const nn::Tensor ref = nn::reference::forward(random->graph(), x, tap);
  nn::Tensor ours(ref.shape);
  for (int n = 0; n < 2; ++n) std::copy(maps[n].data.begin(), maps[n].data.end(), ours.data.begin() + n * maps[0].data.size());
  EXPECT_LT(relative_error(ours, ref), 1e-4);
  // Input is RGB - 128: a grey-128 image gives the same map as a zero input tensor.
  const nn::Tensor grey = random->to_input({cv::Mat(107, 107, CV_8UC3, cv::Scalar::all(128))});
  for (float v : grey.data) ASSERT_EQ(v, 0.f);
}

// OpenCV's DNN module, an independent implementation of the same layers,
// gives the same conv3 map (MatConvNet LRN: alpha not divided by the size).
TEST(Vggm, MatchesOpenCvDnn) {
  const nn::VggmWeights w = nn::random_vggm_weights(9);
  auto ours = nn::make_vggm(w, "random")->new_graph_backbone();
  cv::dnn::Net theirs = opencv_vggm(w);
  cv::Mat img(139, 139, CV_8UC3);
  cv::randu(img, 0, 255);
  const nn::Tensor x = ours->to_input({img});
  const int shape[] = {1, 3, 139, 139};
  cv::Mat blob(4, shape, CV_32F);
  for (int c = 0; c < 3; ++c)
    for (int y = 0; y < 139; ++y)
      for (int xx = 0; xx < 139; ++xx) blob.ptr<float>(0, c, y)[xx] = x.at(0, y, xx, c);
  theirs.setInput(blob);
  const cv::Mat out = theirs.forward();  // 1 x 512 x 5 x 5
  const FeatureMap map = ours->forward({img})[0];
  ASSERT_EQ(out.size[1], map.channels);
  ASSERT_EQ(out.size[2], map.height);
  nn::Tensor a({1, 5, 5, 512}), b({1, 5, 5, 512});
  for (int c = 0; c < 512; ++c)
    for (int y = 0; y < 5; ++y)
      for (int xx = 0; xx < 5; ++xx) {
        a.at(0, y, xx, c) = map.cell(y, xx)[c];
        b.at(0, y, xx, c) = out.ptr<float>(0, c, y)[xx];
      }
  EXPECT_LT(relative_error(a, b), 1e-4);
}
