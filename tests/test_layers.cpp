// Every layer of the oneDNN engine against the naive reference, on seeded
// random data over a table of shapes (ncnn-style: one test per layer); and
// a model's several output taps concatenated.
#include <random>
#include <thread>

#include <omp.h>

#include "nn/channel_means.hpp"
#include "nn/engine.hpp"
#include "nn/graph_backbone.hpp"
#include "nn/reference.hpp"
#include "test_util.hpp"

using namespace ilnet;
using namespace ilnet::nn;

namespace {

Tensor random_tensor(Shape s, unsigned seed, float lo = -1.f, float hi = 1.f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(lo, hi);
  Tensor t(s);
  for (float& v : t.data) v = d(rng);
  return t;
}

ConvParams random_conv(int cin, int cout, int groups, Window w, bool bias, Activation a, unsigned seed) {
  ConvParams p;
  p.window = w, p.cin = cin, p.cout = cout, p.groups = groups, p.activation = a;
  const Tensor weights = random_tensor({1, 1, 1, cout * (cin / groups) * w.kh * w.kw}, seed, -0.5f, 0.5f);
  p.weights = weights.data;
  if (bias) p.bias = random_tensor({1, 1, 1, cout}, seed + 1).data;
  return p;
}

// Max relative error, relative to the largest reference magnitude.
double max_relative_error(const Tensor& a, const Tensor& ref) {
  EXPECT_EQ(a.shape, ref.shape);
  if (a.shape != ref.shape) return 1e9;
  double scale = 1e-6, err = 0;
  for (float v : ref.data) scale = std::max(scale, double(std::abs(v)));
  for (std::size_t i = 0; i < a.data.size(); ++i) err = std::max(err, double(std::abs(a.data[i] - ref.data[i])));
  return err / scale;
}

void expect_engine_matches_reference(const Graph& g, const Tensor& x, double tol = 1e-5) {
  Engine engine(g);
  const int last = int(g.nodes().size()) - 1;
  const Tensor got = engine.forward(x, {last})[0];
  const Tensor want = reference::forward(g, x, last);
  EXPECT_LT(max_relative_error(got, want), tol);
}

Window window(int k, int s, int pad, bool same = false) {
  Window w;
  w.kh = w.kw = k, w.sh = w.sw = s, w.pad_top = w.pad_left = w.pad_bottom = w.pad_right = pad, w.same = same;
  return w;
}

}  // namespace

struct ConvCase {
  int n, h, w, cin, cout, groups, k, stride, pad;
  bool same, bias;
  Activation act;
};

class ConvLayer : public ::testing::TestWithParam<ConvCase> {};

TEST_P(ConvLayer, MatchesReference) {
  const ConvCase c = GetParam();
  Graph g;
  const int in = g.add_input("in", c.cin);
  g.add_conv("conv", in, random_conv(c.cin, c.cout, c.groups, window(c.k, c.stride, c.pad, c.same), c.bias, c.act, 3));
  expect_engine_matches_reference(g, random_tensor({c.n, c.h, c.w, c.cin}, 11));
}

std::string conv_case_name(const ::testing::TestParamInfo<ConvCase>& info) {
  const ConvCase& c = info.param;
  const char* acts[] = {"none", "relu", "relu6", "hardswish", "hardsigmoid"};
  return std::to_string(info.index) + "_n" + std::to_string(c.n) + "_" + std::to_string(c.h) + "x" +
         std::to_string(c.w) + "_c" + std::to_string(c.cin) + "to" + std::to_string(c.cout) + "_g" +
         std::to_string(c.groups) + "_k" + std::to_string(c.k) + "_s" + std::to_string(c.stride) +
         (c.same ? "_same" : "_pad" + std::to_string(c.pad)) + (c.bias ? "_bias" : "") + "_" + acts[int(c.act)];
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, ConvLayer,
    ::testing::Values(ConvCase{1, 9, 9, 3, 8, 1, 3, 1, 0, false, true, Activation::kNone},    // valid 3x3
                      ConvCase{1, 23, 23, 3, 16, 1, 7, 2, 0, false, true, Activation::kRelu},  // VGG-M conv1 shape
                      ConvCase{2, 11, 13, 16, 24, 1, 5, 2, 1, false, false, Activation::kRelu},
                      ConvCase{1, 10, 10, 8, 8, 8, 3, 1, 0, true, true, Activation::kRelu6},   // depthwise same
                      ConvCase{1, 11, 12, 8, 8, 8, 3, 2, 0, true, true, Activation::kHardSwish},  // odd/even same s2
                      ConvCase{3, 8, 8, 12, 6, 3, 3, 1, 1, false, true, Activation::kNone},     // grouped
                      ConvCase{1, 7, 7, 16, 32, 1, 1, 1, 0, false, true, Activation::kHardSigmoid},  // 1x1
                      ConvCase{1, 15, 15, 6, 10, 2, 5, 3, 2, false, true, Activation::kRelu}),
    conv_case_name);

TEST(LrnLayer, MatchesMatConvNetFormula) {
  for (int channels : {5, 12, 96}) {
    Graph g;
    g.add_lrn("lrn", g.add_input("in", channels), LrnParams{5, 2.f, 1e-4f, 0.75f});
    expect_engine_matches_reference(g, random_tensor({2, 6, 7, channels}, channels, -20.f, 20.f));
  }
  // The reference itself against the formula at one point.
  Tensor x({1, 1, 1, 3});
  x.data = {1.f, 2.f, 3.f};
  const Tensor y = reference::lrn(x, LrnParams{5, 2.f, 1e-4f, 0.75f});
  EXPECT_NEAR(y.data[1], 2.f / std::pow(2.f + 1e-4f * 14.f, 0.75f), 1e-7);
}

TEST(PoolLayers, MaxAndAverageMatchReference) {
  struct Case {
    int h, w, k, s, pad;
    bool same;
  };
  for (const Case c : {Case{51, 51, 3, 2, 0, false}, Case{11, 11, 3, 2, 0, false}, Case{10, 9, 3, 2, 0, true},
                       Case{8, 8, 2, 2, 0, false}, Case{7, 7, 3, 1, 1, false}}) {
    for (bool is_max : {true, false}) {
      Graph g;
      const int in = g.add_input("in", 6);
      if (is_max) g.add_max_pool("pool", in, window(c.k, c.s, c.pad, c.same));
      else g.add_avg_pool("pool", in, window(c.k, c.s, c.pad, c.same));
      expect_engine_matches_reference(g, random_tensor({2, c.h, c.w, 6}, c.h * 7 + c.k));
    }
  }
}

TEST(ElementwiseLayers, ActivationsAffineAddMulMatchReference) {
  for (Activation a : {Activation::kRelu, Activation::kRelu6, Activation::kHardSwish, Activation::kHardSigmoid}) {
    Graph g;
    g.add_activation("act", g.add_input("in", 5), a);
    expect_engine_matches_reference(g, random_tensor({2, 4, 3, 5}, 5, -8.f, 8.f));
  }
  {
    Graph g;
    g.add_affine("affine", g.add_input("in", 4), 2.f, -1.f);
    expect_engine_matches_reference(g, random_tensor({1, 5, 5, 4}, 6));
  }
  {
    Graph g;
    const int in = g.add_input("in", 8);
    const int a = g.add_conv("a", in, random_conv(8, 8, 1, window(3, 1, 1), true, Activation::kNone, 1));
    g.add_add("add", a, in);
    expect_engine_matches_reference(g, random_tensor({2, 6, 6, 8}, 7));
  }
  {
    Graph g;
    const int in = g.add_input("in", 8);
    const int s = g.add_global_avg_pool("mean", in);
    g.add_mul("mul", in, s);
    expect_engine_matches_reference(g, random_tensor({2, 5, 4, 8}, 8));
  }
  {  // the pool reading a map an earlier primitive wrote, as in the trunk's squeeze-and-excite blocks
    Graph g;
    const int in = g.add_input("in", 8);
    const int a = g.add_conv("a", in, random_conv(8, 24, 1, window(3, 1, 1), true, Activation::kRelu, 3));
    g.add_mul("mul", a, g.add_global_avg_pool("mean", a));
    expect_engine_matches_reference(g, random_tensor({2, 9, 7, 8}, 10));
  }
  {
    Graph g;
    g.add_softmax("softmax", g.add_global_avg_pool("mean", g.add_input("in", 5)));
    expect_engine_matches_reference(g, random_tensor({3, 2, 2, 5}, 9, -5.f, 5.f));
  }
}

// The engine's own global average pool against the reference's, bit for
// bit, over a table of shapes (channel counts below, at and across the
// kernel's 16-channel blocks; maps below and above its parallel threshold),
// with a team of 1 and of 2: on seeded random data, and on data whose sums
// depend on the order of addition (+-1e17 cancelling each other with small
// values between them, which one order absorbs and another keeps).
TEST(GlobalAvgPoolKernel, MatchesTheReferenceBitForBitForAnyTeam) {
  const Shape shapes[] = {{1, 1, 1, 1},    {1, 3, 5, 7},      {2, 4, 4, 16},  {3, 9, 9, 65},
                          {1, 38, 38, 96}, {2, 19, 19, 528}, {8, 7, 7, 384}, {1, 62, 62, 130}};
  const int team = omp_get_max_threads();
  unsigned seed = 20;
  auto expect_same = [&](const Tensor& x, const char* data) {
    const Shape& s = x.shape;
    const Tensor want = reference::global_avg_pool(x);
    for (int threads : {1, 2}) {
      omp_set_num_threads(threads);
      std::vector<float> got(want.data.size(), -1.f);
      channel_means_nhwc(x.data.data(), got.data(), s.n, s.h * s.w, s.c);
      EXPECT_EQ(got, want.data) << data << " " << s.n << "x" << s.h << "x" << s.w << "x" << s.c << ", team "
                                << threads;
    }
    omp_set_num_threads(team);
  };
  for (const Shape& s : shapes) {
    expect_same(random_tensor(s, ++seed, -4.f, 12.f), "random");
    Tensor absorbing(s);
    for (std::size_t i = 0; i < absorbing.data.size(); ++i) {
      const std::size_t cell = i / std::size_t(s.c), channel = i % std::size_t(s.c);
      absorbing.data[i] = cell % 4 == 0 ? 1e17f : cell % 4 == 2 ? -1e17f : float(1 + channel % 7);
    }
    expect_same(absorbing, "absorbing");
  }
}

// Engines over one graph sharing an EngineShared (as a Model's backbones
// do) compute what an engine of its own does, from two threads at once, and
// reorder each convolution's weights once for both.
TEST(Engine, EnginesSharingWeightsMatchOneOfItsOwnFromTwoThreads) {
  Graph g;
  int x = g.add_input("in", 3);
  x = g.add_conv("c1", x, random_conv(3, 16, 1, window(3, 1, 1), true, Activation::kRelu, 7));
  const int tap = g.add_conv("c2", x, random_conv(16, 8, 1, window(3, 2, 1), true, Activation::kNone, 8));
  const Tensor input = random_tensor({2, 19, 17, 3}, 11);
  Engine alone(g);
  const Tensor want = alone.forward(input, {tap})[0];
  auto shared = std::make_shared<EngineShared>();
  Engine first(g, shared), second(g, shared);
  Tensor a, b;
  std::thread ta([&] { for (int i = 0; i < 5; ++i) a = first.forward(input, {tap})[0]; });
  std::thread tb([&] { for (int i = 0; i < 5; ++i) b = second.forward(input, {tap})[0]; });
  ta.join();
  tb.join();
  EXPECT_EQ(a.data, want.data);
  EXPECT_EQ(b.data, want.data);
  EXPECT_EQ(shared->reordered_weights(), 2u);  // one per convolution, not one per engine
}

TEST(Engine, CachesOnePlanPerShapeAndReusesBuffers) {
  Graph g;
  int x = g.add_input("in", 3);
  x = g.add_conv("c1", x, random_conv(3, 8, 1, window(3, 1, 1), true, Activation::kRelu, 1));
  const int tap1 = g.add_conv("c2", x, random_conv(8, 8, 1, window(3, 2, 1), true, Activation::kRelu, 2));
  x = g.add_conv("c3", tap1, random_conv(8, 8, 1, window(3, 1, 1), true, Activation::kRelu, 3));
  const int tap2 = g.add_conv("c4", x, random_conv(8, 4, 1, window(3, 2, 1), true, Activation::kNone, 4));
  Engine engine(g);
  const Tensor a = random_tensor({1, 16, 16, 3}, 1), b = random_tensor({2, 20, 12, 3}, 2);
  for (int rep = 0; rep < 2; ++rep) {
    const auto outs = engine.forward(a, {tap1, tap2});
    ASSERT_EQ(outs.size(), 2u);
    EXPECT_LT(max_relative_error(outs[0], reference::forward(g, a, tap1)), 1e-5);
    EXPECT_LT(max_relative_error(outs[1], reference::forward(g, a, tap2)), 1e-5);
    EXPECT_LT(max_relative_error(engine.forward(b, {tap2})[0], reference::forward(g, b, tap2)), 1e-5);
  }
  EXPECT_EQ(engine.plans(), 2u);
  // Another OpenMP team size gets plans of its own (oneDNN sizes a
  // primitive's work split for its team), with the same results.
  const int team = omp_get_max_threads();
  omp_set_num_threads(team == 1 ? 2 : 1);
  EXPECT_LT(max_relative_error(engine.forward(a, {tap1, tap2})[1], reference::forward(g, a, tap2)), 1e-5);
  omp_set_num_threads(team);
  EXPECT_EQ(engine.plans(), 3u);
  EXPECT_THROW(engine.forward(random_tensor({1, 16, 16, 4}, 3), {tap2}), Error);  // wrong channel count
  Graph valid;
  valid.add_conv("c", valid.add_input("in", 3), random_conv(3, 4, 1, window(3, 1, 0), true, Activation::kNone, 5));
  Engine small(valid);
  EXPECT_THROW(small.forward(random_tensor({1, 2, 2, 3}, 3), {1}), Error);  // input smaller than the window
}

namespace {

// A toy same-padding trunk, seeded weights: conv 3x3 s2 (4 ch) -> conv 3x3
// s1 (5 ch), and two taps on other cells: conv 3x3 s2 on top (a coarser
// map) and conv 2x2 s1 (the same map size, centres half a cell off).
struct ToyTrunk {
  Graph g;
  int a, b, coarser, shifted;
  ToyTrunk() {
    auto conv = [](int cin, int cout, int k, int stride, unsigned seed) {
      Window w;
      w.kh = w.kw = k, w.sh = w.sw = stride, w.same = true;
      return random_conv(cin, cout, 1, w, true, Activation::kRelu, seed);
    };
    const int in = g.add_input("in", 3);
    a = g.add_conv("a", in, conv(3, 4, 3, 2, 21));
    b = g.add_conv("b", a, conv(4, 5, 3, 1, 22));
    coarser = g.add_conv("coarser", b, conv(5, 2, 3, 2, 23));
    shifted = g.add_conv("shifted", b, conv(5, 2, 2, 1, 24));
  }
};

}  // namespace

// Each cell holds the taps' channels in tap order, exactly what each tap
// alone gives, image by image of a batch; taps on other cells are refused.
TEST(GraphModel, SeveralTapsConcatenateTheirChannelsCellByCell) {
  const ToyTrunk toy;
  ilnet::BackboneInfo info;
  info.name = "toy";
  const auto both = GraphModel::create(info, toy.g, std::vector<int>{toy.a, toy.b}, {});
  const auto first = GraphModel::create(info, toy.g, toy.a, {}), second = GraphModel::create(info, toy.g, toy.b, {});
  EXPECT_EQ(both->info().channels, 9);
  EXPECT_EQ(both->info().receptive_field, second->info().receptive_field);
  cv::Mat img0(41, 37, CV_8UC3), img1(41, 37, CV_8UC3);
  cv::randu(img0, 0, 255), cv::randu(img1, 0, 255);
  const auto net = both->new_backbone();
  const auto maps = net->forward({img0, img1});
  const auto ma = first->new_backbone()->forward({img0, img1}), mb = second->new_backbone()->forward({img0, img1});
  ASSERT_EQ(maps.size(), 2u);
  for (int n = 0; n < 2; ++n) {
    const ilnet::FeatureMap& m = maps[n];
    ASSERT_EQ(m.height, ma[n].height);
    ASSERT_EQ(m.width, ma[n].width);
    ASSERT_EQ(m.channels, 9);
    int differing = 0;
    for (int r = 0; r < m.height; ++r)
      for (int c = 0; c < m.width; ++c) {
        for (int k = 0; k < 4; ++k) differing += m.cell(r, c)[k] != ma[n].cell(r, c)[k];
        for (int k = 0; k < 5; ++k) differing += m.cell(r, c)[4 + k] != mb[n].cell(r, c)[k];
      }
    EXPECT_EQ(differing, 0) << "image " << n;
  }
  EXPECT_NE(maps[0].data, maps[1].data);
  EXPECT_EQ(net->cell_center(2, 3, {37, 41}), first->new_backbone()->cell_center(2, 3, {37, 41}));
  for (const int other : {toy.coarser, toy.shifted}) {
    const std::string name = toy.g.node(other).name;
    EXPECT_NE(ilnet::test::error_of([&] { GraphModel::create(info, toy.g, std::vector<int>{toy.b, other}, {}); })
                  .find("backbone toy: tap '" + name + "' has other cells than 'b'"),
              std::string::npos)
        << name;
  }
  const std::string no_tap = ilnet::test::error_of([&] { GraphModel::create(info, toy.g, std::vector<int>{}, {}); });
  EXPECT_NE(no_tap.find("no output tap"), std::string::npos);
}
