// TFLite flatbuffers (uint8 quantised MobileNetV1): weights dequantised,
// real = scale * (q - zero_point), and run in float.
#include <fstream>
#include <map>

#include "flatbuffer.hpp"
#include "models.hpp"

namespace ilnet::nn {

namespace {

// TFLite's BuiltinOperator codes and enums used here.
enum : int { kAdd = 0, kAvgPool = 1, kConv2d = 3, kDepthwise = 4, kFullyConnected = 9, kMaxPool = 17, kRelu = 19,
             kRelu6 = 21, kReshape = 22, kSoftmax = 25, kSqueeze = 43 };
enum : int { kFloat32 = 0, kInt32 = 2, kUint8 = 3, kInt8 = 9 };

struct TensorInfo {
  std::vector<int> shape;
  int type = 0;
  std::uint32_t buffer = 0;
  std::string name;
  std::vector<float> scale;
  std::vector<std::int64_t> zero_point;
};

Activation fused(int code, const std::string& origin, const std::string& op) {
  switch (code) {
    case 0:
      return Activation::kNone;
    case 1:
      return Activation::kRelu;
    case 3:
      return Activation::kRelu6;
    default:
      throw Error(origin + ": operator " + op + " has an unsupported fused activation " + std::to_string(code));
  }
}

// Kernel sizes and strides beyond this are refused as corrupt.
constexpr int kMaxWindow = 1024;

}  // namespace

static ImportedGraph import_tflite_graph(const std::filesystem::path& file, const std::vector<std::string>& outputs) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw Error(file.string() + ": no such model file");
  std::ifstream in(file, std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 8 || std::memcmp(bytes.data() + 4, "TFL3", 4) != 0)
    throw Error(file.string() + ": not a TFLite model (no TFL3 identifier)");
  const FlatBuffer fb(std::move(bytes), file.string());
  const auto model = fb.root();
  std::vector<int> op_codes;
  for (const auto& oc : model.tables(1))
    op_codes.push_back(std::max<int>(oc.scalar<std::int8_t>(0), oc.scalar<std::int32_t>(3)));
  const auto subgraphs = model.tables(2);
  if (subgraphs.empty()) fb.corrupt("no subgraph");
  const auto buffers = model.tables(4);
  const auto& sg = subgraphs[0];

  std::vector<TensorInfo> tensors;
  for (const auto& t : sg.tables(0)) {
    TensorInfo info;
    info.shape = t.scalars<std::int32_t>(0);
    info.type = t.scalar<std::int8_t>(1);
    info.buffer = t.scalar<std::uint32_t>(2);
    info.name = t.string(3);
    if (t.has(4)) {
      const auto q = t.table(4);
      info.scale = q.scalars<float>(2);
      info.zero_point = q.scalars<std::int64_t>(3);
    }
    tensors.push_back(std::move(info));
  }
  auto tensor_at = [&](std::int32_t index) -> const TensorInfo& {
    if (index < 0 || std::size_t(index) >= tensors.size())
      fb.corrupt("tensor index " + std::to_string(index) + " of " + std::to_string(tensors.size()));
    return tensors[std::size_t(index)];
  };
  // A weight tensor's shape: `rank` dimensions, each at least 1.
  auto weight_shape = [&](const TensorInfo& t, std::size_t rank) {
    if (t.shape.size() != rank) fb.corrupt("tensor " + t.name + " is not " + std::to_string(rank) + "-D");
    for (int d : t.shape)
      if (d < 1) fb.corrupt("tensor " + t.name + " has a dimension " + std::to_string(d));
    return t.shape;
  };
  auto values = [&](std::int32_t index) {
    const TensorInfo& t = tensor_at(index);
    if (t.buffer >= buffers.size()) fb.corrupt("tensor buffer index");
    const auto [n, first] = buffers[t.buffer].vector(0);
    // Dimensions at least 1 and their product within the data, so that the
    // count neither wraps nor asks for more memory than the file holds.
    std::size_t count = 1;
    for (int d : t.shape) {
      if (d < 1) fb.corrupt("tensor " + t.name + " has a dimension " + std::to_string(d));
      count *= std::size_t(d);
      if (count > n) break;
    }
    const std::size_t width = t.type == kUint8 || t.type == kInt8 ? 1 : 4;
    if (count > n || n != count * width) fb.corrupt("tensor " + t.name + " has " + std::to_string(n) + " bytes of data");
    const std::uint8_t* p = fb.data(first, n);
    std::vector<float> out(count);
    const float scale = t.scale.empty() ? 1.f : t.scale[0];
    const float zero = t.zero_point.empty() ? 0.f : float(t.zero_point[0]);
    for (std::size_t i = 0; i < count; ++i) {
      if (t.type == kUint8) out[i] = scale * (float(p[i]) - zero);
      else if (t.type == kInt8) out[i] = scale * (float(std::int8_t(p[i])) - zero);
      else if (t.type == kInt32) {
        std::int32_t v;
        std::memcpy(&v, p + 4 * i, 4);
        out[i] = t.scale.empty() ? float(v) : scale * (float(v) - zero);
      } else if (t.type == kFloat32) {
        std::memcpy(&out[i], p + 4 * i, 4);
      } else {
        fb.corrupt("tensor " + t.name + " has unsupported type " + std::to_string(t.type));
      }
    }
    return out;
  };

  ImportedGraph out;
  Graph& g = out.graph;
  std::map<int, int> node_of;  // tensor index -> graph node
  const auto inputs = sg.scalars<std::int32_t>(1);
  if (inputs.size() != 1) fb.corrupt("expected one input tensor");
  const TensorInfo& input = tensor_at(inputs[0]);
  if (input.shape.empty() || input.shape.back() < 1 || input.shape.back() > 1 << 16)
    fb.corrupt("input tensor " + input.name + " has no channel dimension");
  node_of[inputs[0]] = g.add_input(input.name, input.shape.back());
  const std::string origin = file.string();
  auto check_window = [&](const Window& w, const std::string& name) {
    for (int v : {w.kh, w.kw, w.sh, w.sw})
      if (v < 1 || v > kMaxWindow)
        throw Error(origin + ": operator " + name + " has a window or stride of " + std::to_string(v) +
                    " (1 to 1024 expected)");
  };

  for (const auto& op : sg.tables(3)) {
    const std::uint32_t opcode_index = op.scalar<std::uint32_t>(0);
    if (opcode_index >= op_codes.size()) fb.corrupt("operator code index");
    const int code = op_codes[opcode_index];
    const auto ins = op.scalars<std::int32_t>(1);
    const auto outs = op.scalars<std::int32_t>(2);
    if (ins.empty() || outs.size() != 1) fb.corrupt("operator arity");
    const std::string name = tensor_at(outs[0]).name;
    auto arg = [&](std::size_t k) {
      if (k >= ins.size()) throw Error(origin + ": operator " + name + " has too few inputs");
      return ins[k];
    };
    auto input_node = [&](std::size_t k) {
      const auto it = node_of.find(arg(k));
      if (it == node_of.end()) throw Error(origin + ": operator " + name + " reads a tensor no operator produced");
      return it->second;
    };
    const bool has_options = op.has(4);
    int id = -1;
    if (code == kConv2d || code == kDepthwise || code == kFullyConnected) {
      const TensorInfo& w = tensor_at(arg(1));
      const std::vector<int> ws = weight_shape(w, code == kFullyConnected ? 2 : 4);
      const std::vector<float> wv = values(arg(1));
      ConvParams p;
      if (ins.size() > 2 && ins[2] >= 0) p.bias = values(ins[2]);
      if (code == kFullyConnected) {  // [out][in] -> 1x1 conv
        p.cout = ws[0], p.cin = ws[1];
        p.weights = wv;
        if (has_options) p.activation = fused(op.table(4).scalar<std::int8_t>(0), origin, name);
      } else {
        const auto o = op.table(4);
        const bool depthwise = code == kDepthwise;
        const int kh = ws[1], kw = ws[2];
        p.window.kh = kh, p.window.kw = kw;
        p.window.same = o.scalar<std::int8_t>(0) == 0;
        p.window.sw = o.scalar<std::int32_t>(1, 1);
        p.window.sh = o.scalar<std::int32_t>(2, 1);
        check_window(p.window, name);
        p.activation = fused(o.scalar<std::int8_t>(depthwise ? 4 : 3), origin, name);
        if (o.scalar<std::int32_t>(depthwise ? 5 : 4, 1) != 1 || o.scalar<std::int32_t>(depthwise ? 6 : 5, 1) != 1)
          throw Error(origin + ": operator " + name + " is dilated (unsupported)");
        if (depthwise) {  // [1][kh][kw][cout], groups = cin
          p.cout = ws[3];
          const TensorInfo& x = tensor_at(ins[0]);
          if (x.shape.empty()) fb.corrupt("tensor " + x.name + " has no channel dimension");
          p.cin = p.groups = x.shape.back();
          p.weights.resize(wv.size());
          for (int y = 0; y < kh; ++y)
            for (int x = 0; x < kw; ++x)
              for (int c = 0; c < p.cout; ++c) p.weights[(std::size_t(c) * kh + y) * kw + x] = wv[(std::size_t(y) * kw + x) * p.cout + c];
        } else {  // [cout][kh][kw][cin] -> OIHW
          p.cout = ws[0], p.cin = ws[3];
          p.weights.resize(wv.size());
          for (int o2 = 0; o2 < p.cout; ++o2)
            for (int y = 0; y < kh; ++y)
              for (int x = 0; x < kw; ++x)
                for (int i = 0; i < p.cin; ++i)
                  p.weights[((std::size_t(o2) * p.cin + i) * kh + y) * kw + x] =
                      wv[((std::size_t(o2) * kh + y) * kw + x) * p.cin + i];
        }
      }
      id = g.add_conv(name, input_node(0), std::move(p));
    } else if (code == kAvgPool || code == kMaxPool) {
      const auto o = op.table(4);
      Window w;
      w.same = o.scalar<std::int8_t>(0) == 0;
      w.sw = o.scalar<std::int32_t>(1, 1), w.sh = o.scalar<std::int32_t>(2, 1);
      w.kw = o.scalar<std::int32_t>(3, 1), w.kh = o.scalar<std::int32_t>(4, 1);
      check_window(w, name);
      id = code == kAvgPool ? g.add_avg_pool(name, input_node(0), w) : g.add_max_pool(name, input_node(0), w);
    } else if (code == kRelu || code == kRelu6) {
      id = g.add_activation(name, input_node(0), code == kRelu ? Activation::kRelu : Activation::kRelu6);
    } else if (code == kAdd) {
      id = g.add_add(name, input_node(0), input_node(1));
    } else if (code == kSoftmax) {
      id = g.add_softmax(name, input_node(0));
    } else if (code == kReshape || code == kSqueeze) {
      id = input_node(0);  // only ever applied to 1x1 maps here: NHWC data is unchanged
    } else {
      throw Error(origin + ": operator " + name + " has unsupported TFLite op code " + std::to_string(code));
    }
    node_of[outs[0]] = id;
  }
  // TFLite joins the names of folded ops with ';': match the first one.
  for (const auto& want : outputs) {
    int found = -1;
    for (const auto& [tensor, node] : node_of)
      if (tensors[tensor].name.substr(0, tensors[tensor].name.find(';')).find(want) != std::string::npos) found = node;
    if (found < 0) throw Error(origin + ": no tensor named like '" + want + "'");
    out.outputs.push_back(found);
  }
  return out;
}

ImportedGraph import_tflite(const std::filesystem::path& file, const std::vector<std::string>& outputs) {
  try {
    return import_tflite_graph(file, outputs);
  } catch (const Error& e) {
    // The graph's own checks ("layer X: ...") get the file's name; tensor
    // names come from the file: keep the message one line.
    std::string msg = e.what();
    for (char& c : msg)
      if ((unsigned char)c < 0x20 || c == 0x7f) c = '?';
    if (msg.rfind(file.string(), 0) == 0) throw Error(msg);
    throw Error(file.string() + ": " + msg);
  }
}

}  // namespace ilnet::nn
