#pragma once
// A CNN as a small graph of layers (ncnn-style layering: this file describes
// networks, engine.hpp runs them on oneDNN, reference.hpp runs them naively).
//
// Tensors are NHWC float32: a cell's C-vector is contiguous. Convolution
// weights are stored OIHW per group: [cout][cin/groups][kh][kw].
#include <string>
#include <vector>

namespace ilnet::nn {

struct Shape {
  int n = 1, h = 0, w = 0, c = 0;
  std::size_t size() const { return std::size_t(n) * h * w * c; }
  bool operator==(const Shape& o) const { return n == o.n && h == o.h && w == o.w && c == o.c; }
  bool operator!=(const Shape& o) const { return !(*this == o); }
};

struct Tensor {
  Shape shape;
  std::vector<float> data;
  Tensor() = default;
  explicit Tensor(Shape s) : shape(s), data(s.size(), 0.f) {}
  float& at(int n, int y, int x, int c) { return data[((std::size_t(n) * shape.h + y) * shape.w + x) * shape.c + c]; }
  float at(int n, int y, int x, int c) const {
    return data[((std::size_t(n) * shape.h + y) * shape.w + x) * shape.c + c];
  }
};

enum class Activation { kNone, kRelu, kRelu6, kHardSwish, kHardSigmoid };

// Spatial window of a convolution or pooling. With `same` (TensorFlow's SAME)
// the pads depend on the input size: out = ceil(in / stride), the odd pixel
// of padding goes after. Otherwise pads are explicit and out =
// floor((in + pad_before + pad_after - k) / stride) + 1.
struct Window {
  int kh = 1, kw = 1, sh = 1, sw = 1;
  int pad_top = 0, pad_left = 0, pad_bottom = 0, pad_right = 0;
  bool same = false;
};

struct ResolvedWindow {
  int out_h, out_w, pad_top, pad_left, pad_bottom, pad_right;
};
// Throws ilnet::Error when the input is smaller than the window.
ResolvedWindow resolve(const Window& w, int in_h, int in_w, const std::string& layer);

struct ConvParams {
  Window window;
  int cin = 0, cout = 0, groups = 1;
  std::vector<float> weights;  // [cout][cin/groups][kh][kw]
  std::vector<float> bias;     // [cout] or empty
  Activation activation = Activation::kNone;
  // The 1/6 of hard-swish x * relu6(x + 3) * k and hard-sigmoid relu6(x + 3) * k,
  // as the model stores it (float16 models give 0.16663, not 1/6).
  float hard_scale = 1.f / 6.f;
};

// Across channels, MatConvNet's form: y = x / (k + alpha * sum_{n window} x^2)^beta.
struct LrnParams {
  int size = 5;
  float k = 2, alpha = 1e-4f, beta = 0.75f;
};

enum class OpKind {
  kInput,
  kConv,            // convolution (groups, depthwise) + bias + activation
  kActivation,      // relu / relu6 / hard-swish / hard-sigmoid
  kAffine,          // y = scale * x + shift (scalars)
  kLrn,
  kMaxPool,
  kAvgPool,         // average over the window, padding not counted
  kGlobalAvgPool,   // mean over H and W -> 1x1
  kAdd,             // elementwise sum of two tensors of one shape (residual)
  kMul,             // x * y, y broadcast from 1x1xC (channel scaling)
  kSoftmax,         // over channels
};

struct Node {
  std::string name;
  OpKind kind = OpKind::kInput;
  std::vector<int> inputs;
  ConvParams conv;       // kConv
  Window window;         // pooling
  LrnParams lrn;
  Activation activation = Activation::kNone;  // kActivation
  float hard_scale = 1.f / 6.f;               // kActivation: see ConvParams
  float scale = 1, shift = 0;                 // kAffine
  int channels = 0;      // kInput
};

class Graph {
 public:
  int add_input(const std::string& name, int channels);
  int add_conv(const std::string& name, int input, ConvParams params);
  int add_activation(const std::string& name, int input, Activation a, float hard_scale = 1.f / 6.f);
  int add_affine(const std::string& name, int input, float scale, float shift);
  int add_lrn(const std::string& name, int input, LrnParams p);
  int add_max_pool(const std::string& name, int input, Window w);
  int add_avg_pool(const std::string& name, int input, Window w);
  int add_global_avg_pool(const std::string& name, int input);
  int add_add(const std::string& name, int a, int b);
  int add_mul(const std::string& name, int x, int channel_scale);
  int add_softmax(const std::string& name, int input);

  const std::vector<Node>& nodes() const { return nodes_; }
  std::vector<Node>& nodes() { return nodes_; }
  const Node& node(int id) const { return nodes_.at(id); }
  // Node id by name; -1 when absent.
  int find(const std::string& name) const;

  // Output shape of every node up to `last` for an input of `input` shape.
  // Throws ilnet::Error naming the layer when the input is too small.
  std::vector<Shape> infer_shapes(Shape input, int last) const;

  // Nodes `last` depends on, in execution (id) order.
  std::vector<int> needed(int last) const;

 private:
  int add(Node n);
  std::vector<Node> nodes_;
};

// Where output position `pos` (0-based, along rows when `vertical`) of node
// `tap` sits in the input, for an input of `input` shape: each convolution
// or pooling maps p -> p * stride - pad_before + (k - 1) / 2 (pads resolved
// for the actual input size).
double input_position(const Graph& g, int tap, Shape input, double pos, bool vertical);

// Receptive field of one cell of `tap`, in input pixels (ignoring clipping).
int receptive_field(const Graph& g, int tap, Shape input, bool vertical);

// Multiply-adds x 2 of the convolutions needed for `tap`, for one input.
double conv_flops(const Graph& g, int tap, Shape input);

// Output shape of a node from its input shapes.
Shape output_shape(const Node& node, const std::vector<Shape>& inputs);

}  // namespace ilnet::nn
