#include "graph.hpp"

#include <algorithm>

#include "ilnet/error.hpp"

namespace ilnet::nn {

ResolvedWindow resolve(const Window& w, int in_h, int in_w, const std::string& layer) {
  ResolvedWindow r{};
  if (w.same) {
    r.out_h = (in_h + w.sh - 1) / w.sh;
    r.out_w = (in_w + w.sw - 1) / w.sw;
    const int pad_h = std::max((r.out_h - 1) * w.sh + w.kh - in_h, 0);
    const int pad_w = std::max((r.out_w - 1) * w.sw + w.kw - in_w, 0);
    r.pad_top = pad_h / 2, r.pad_bottom = pad_h - pad_h / 2;
    r.pad_left = pad_w / 2, r.pad_right = pad_w - pad_w / 2;
  } else {
    r.pad_top = w.pad_top, r.pad_left = w.pad_left, r.pad_bottom = w.pad_bottom, r.pad_right = w.pad_right;
    const int span_h = in_h + r.pad_top + r.pad_bottom - w.kh, span_w = in_w + r.pad_left + r.pad_right - w.kw;
    if (span_h < 0 || span_w < 0)
      throw Error("layer " + layer + ": input " + std::to_string(in_h) + "x" + std::to_string(in_w) +
                  " is smaller than its " + std::to_string(w.kh) + "x" + std::to_string(w.kw) + " window");
    r.out_h = span_h / w.sh + 1;
    r.out_w = span_w / w.sw + 1;
  }
  return r;
}

int Graph::add(Node n) {
  for (int in : n.inputs)
    if (in < 0 || in >= int(nodes_.size())) throw Error("layer " + n.name + ": input is not an earlier layer");
  nodes_.push_back(std::move(n));
  return int(nodes_.size()) - 1;
}

int Graph::add_input(const std::string& name, int channels) {
  Node n;
  n.name = name, n.kind = OpKind::kInput, n.channels = channels;
  return add(std::move(n));
}

static void check_conv(const std::string& name, const ConvParams& p) {
  const std::size_t expect = std::size_t(p.cout) * (p.groups ? p.cin / p.groups : 0) * p.window.kh * p.window.kw;
  if (p.groups < 1 || p.cin % p.groups || p.cout % p.groups || p.weights.size() != expect || expect == 0)
    throw Error("layer " + name + ": convolution weights do not match " + std::to_string(p.cout) + "x" +
                std::to_string(p.cin) + "/" + std::to_string(p.groups) + "x" + std::to_string(p.window.kh) + "x" +
                std::to_string(p.window.kw));
  if (!p.bias.empty() && int(p.bias.size()) != p.cout) throw Error("layer " + name + ": bias size mismatch");
}

int Graph::add_conv(const std::string& name, int input, ConvParams params) {
  check_conv(name, params);
  Node n;
  n.name = name, n.kind = OpKind::kConv, n.inputs = {input}, n.conv = std::move(params);
  return add(std::move(n));
}

int Graph::add_activation(const std::string& name, int input, Activation a, float hard_scale) {
  Node n;
  n.name = name, n.kind = OpKind::kActivation, n.inputs = {input}, n.activation = a, n.hard_scale = hard_scale;
  return add(std::move(n));
}

int Graph::add_affine(const std::string& name, int input, float scale, float shift) {
  Node n;
  n.name = name, n.kind = OpKind::kAffine, n.inputs = {input}, n.scale = scale, n.shift = shift;
  return add(std::move(n));
}

int Graph::add_lrn(const std::string& name, int input, LrnParams p) {
  Node n;
  n.name = name, n.kind = OpKind::kLrn, n.inputs = {input}, n.lrn = p;
  return add(std::move(n));
}

int Graph::add_max_pool(const std::string& name, int input, Window w) {
  Node n;
  n.name = name, n.kind = OpKind::kMaxPool, n.inputs = {input}, n.window = w;
  return add(std::move(n));
}

int Graph::add_avg_pool(const std::string& name, int input, Window w) {
  Node n;
  n.name = name, n.kind = OpKind::kAvgPool, n.inputs = {input}, n.window = w;
  return add(std::move(n));
}

int Graph::add_global_avg_pool(const std::string& name, int input) {
  Node n;
  n.name = name, n.kind = OpKind::kGlobalAvgPool, n.inputs = {input};
  return add(std::move(n));
}

int Graph::add_add(const std::string& name, int a, int b) {
  Node n;
  n.name = name, n.kind = OpKind::kAdd, n.inputs = {a, b};
  return add(std::move(n));
}

int Graph::add_mul(const std::string& name, int x, int channel_scale) {
  Node n;
  n.name = name, n.kind = OpKind::kMul, n.inputs = {x, channel_scale};
  return add(std::move(n));
}

int Graph::add_softmax(const std::string& name, int input) {
  Node n;
  n.name = name, n.kind = OpKind::kSoftmax, n.inputs = {input};
  return add(std::move(n));
}

int Graph::find(const std::string& name) const {
  for (std::size_t i = 0; i < nodes_.size(); ++i)
    if (nodes_[i].name == name) return int(i);
  return -1;
}

Shape output_shape(const Node& node, const std::vector<Shape>& in) {
  switch (node.kind) {
    case OpKind::kInput:
      return in.at(0);
    case OpKind::kConv: {
      if (in[0].c != node.conv.cin)
        throw Error("layer " + node.name + ": expects " + std::to_string(node.conv.cin) + " channels, gets " +
                    std::to_string(in[0].c));
      const auto r = resolve(node.conv.window, in[0].h, in[0].w, node.name);
      return {in[0].n, r.out_h, r.out_w, node.conv.cout};
    }
    case OpKind::kMaxPool:
    case OpKind::kAvgPool: {
      const auto r = resolve(node.window, in[0].h, in[0].w, node.name);
      return {in[0].n, r.out_h, r.out_w, in[0].c};
    }
    case OpKind::kGlobalAvgPool:
      return {in[0].n, 1, 1, in[0].c};
    case OpKind::kAdd:
      if (in[0] != in[1]) throw Error("layer " + node.name + ": adds tensors of different shapes");
      return in[0];
    case OpKind::kMul:
      if (in[1].h != 1 || in[1].w != 1 || in[1].c != in[0].c || in[1].n != in[0].n)
        throw Error("layer " + node.name + ": multiplies by a tensor that is not 1x1xC");
      return in[0];
    default:
      return in[0];
  }
}

std::vector<Shape> Graph::infer_shapes(Shape input, int last) const {
  std::vector<Shape> shapes(nodes_.size());
  for (int id : needed(last)) {
    const Node& n = nodes_[id];
    std::vector<Shape> in;
    if (n.kind == OpKind::kInput) {
      if (input.c != n.channels)
        throw Error("network input has " + std::to_string(n.channels) + " channels, got " + std::to_string(input.c));
      in.push_back(input);
    }
    for (int i : n.inputs) in.push_back(shapes[i]);
    shapes[id] = output_shape(n, in);
  }
  return shapes;
}

std::vector<int> Graph::needed(int last) const {
  std::vector<char> need(nodes_.size(), 0);
  if (last < 0 || last >= int(nodes_.size())) throw Error("no such layer in the network");
  need[last] = 1;
  for (int id = last; id >= 0; --id)
    if (need[id])
      for (int in : nodes_[id].inputs) need[in] = 1;
  std::vector<int> order;
  for (int id = 0; id <= last; ++id)
    if (need[id]) order.push_back(id);
  return order;
}

namespace {

// Geometry of a node's cells in input pixels, along one axis: cell k is
// centred at first + k * jump and sees `field` pixels.
struct AxisGeometry {
  double first = 0;
  int jump = 1, field = 1;
};

// Forward over the graph: a convolution or pooling with kernel k, stride s
// and leading pad p maps (first, jump, field) to (first + ((k-1)/2 - p) jump,
// jump s, field + (k-1) jump). Where paths join (residual add, channel
// scaling) the one with the larger field is kept; their centres agree.
AxisGeometry geometry(const Graph& g, int tap, Shape input, bool vertical) {
  const auto shapes = g.infer_shapes(input, tap);
  std::vector<AxisGeometry> geo(g.nodes().size());
  for (int id : g.needed(tap)) {
    const Node& n = g.node(id);
    if (n.kind == OpKind::kInput) continue;
    AxisGeometry in = geo[n.inputs[0]];
    for (int other : n.inputs)
      if (geo[other].field > in.field) in = geo[other];
    const Window* w = n.kind == OpKind::kConv ? &n.conv.window
                      : (n.kind == OpKind::kMaxPool || n.kind == OpKind::kAvgPool) ? &n.window
                                                                                    : nullptr;
    if (w) {
      const Shape& s = shapes[n.inputs[0]];
      const ResolvedWindow r = resolve(*w, s.h, s.w, n.name);
      const int k = vertical ? w->kh : w->kw, stride = vertical ? w->sh : w->sw;
      const int pad = vertical ? r.pad_top : r.pad_left;
      in.first += ((k - 1) / 2.0 - pad) * in.jump;
      in.field += (k - 1) * in.jump;
      in.jump *= stride;
    }
    geo[id] = in;
  }
  return geo[tap];
}

}  // namespace

double input_position(const Graph& g, int tap, Shape input, double pos, bool vertical) {
  const AxisGeometry a = geometry(g, tap, input, vertical);
  return a.first + pos * a.jump;
}

double conv_flops(const Graph& g, int tap, Shape input) {
  const auto shapes = g.infer_shapes(input, tap);
  double flops = 0;
  auto conv = [&](const ConvParams& c, const Shape& out) {
    flops += 2.0 * out.n * out.h * out.w * c.cout * (c.cin / c.groups) * c.window.kh * c.window.kw;
  };
  for (int id : g.needed(tap)) {
    const Node& n = g.node(id);
    if (n.kind == OpKind::kConv) conv(n.conv, shapes[id]);
  }
  return flops;
}

int receptive_field(const Graph& g, int tap, Shape input, bool vertical) {
  return geometry(g, tap, input, vertical).field;
}

}  // namespace ilnet::nn
