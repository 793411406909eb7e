// TensorFlow.js graph models (model.json + binary shards).
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "ilnet/error.hpp"
#include "models.hpp"
#include "util/deep_stack.hpp"

namespace ilnet::nn {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

struct Constant {
  std::vector<int> shape;
  std::vector<float> values;
};

// A JSON value for a one-line message; lists and objects only named (dump()
// recurses, and a file may nest them deeply).
std::string shown(const json& v) {
  if (v.is_array()) return "a list";
  if (v.is_object()) return "an object";
  const std::string s = v.dump(-1, ' ', true, json::error_handler_t::replace);
  return s.size() > 40 ? s.substr(0, 37) + "..." : s;
}

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = std::uint32_t(h & 0x8000) << 16;
  std::uint32_t exp = (h >> 10) & 0x1f, mant = h & 0x3ff, bits;
  if (exp == 0) {
    if (mant == 0) {
      bits = sign;
    } else {  // subnormal: normalise
      exp = 127 - 15 + 1;
      while (!(mant & 0x400)) mant <<= 1, --exp;
      bits = sign | (exp << 23) | ((mant & 0x3ff) << 13);
    }
  } else if (exp == 31) {
    bits = sign | 0x7f800000 | (mant << 13);
  } else {
    bits = sign | ((exp + 127 - 15) << 23) | (mant << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

std::string base64_decode(const std::string& in) {
  static const std::string chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned val = 0;
  int bits = -8;
  for (unsigned char c : in) {
    const auto pos = chars.find(char(c));
    if (pos == std::string::npos) break;
    val = ((val << 6) | unsigned(pos)) & 0xffffffu;
    bits += 6;
    if (bits >= 0) {
      out.push_back(char((val >> bits) & 0xff));
      bits -= 8;
    }
  }
  return out;
}

class TfjsReader {
 public:
  explicit TfjsReader(const fs::path& file) : file_(file) {
    std::error_code ec;
    if (!fs::exists(file, ec)) fail(file, "no such model file (run scripts/fetch_models.sh)");
    std::ifstream in(file);
    if (!in) fail(file, "cannot be opened for reading");
    try {
      model_ = json::parse(in);
    } catch (const json::exception& e) {
      fail(file, std::string("invalid JSON: ") + e.what());
    }
    if (!model_.contains("modelTopology") || !model_["modelTopology"].contains("node") ||
        !model_.contains("weightsManifest"))
      fail(file, "not a tfjs graph model (no modelTopology.node / weightsManifest)");
    const json& node_list = model_["modelTopology"]["node"];
    if (!node_list.is_array()) fail(file, "modelTopology.node is not a list");
    for (const auto& n : node_list) {
      if (!n.is_object() || !n.contains("name") || !n["name"].is_string() || !n.contains("op") || !n["op"].is_string())
        fail(file, "modelTopology.node holds a node without a string name and op");
      nodes_[n["name"].get<std::string>()] = &n;
    }
    read_weights();
  }

  const json& node(const std::string& name) const {
    const auto it = nodes_.find(name);
    if (it == nodes_.end()) fail(file_, "graph has no node '" + name + "'");
    return *it->second;
  }
  bool has_node(const std::string& name) const { return nodes_.count(name) > 0; }
  const std::map<std::string, const json*>& nodes() const { return nodes_; }

  const Constant& constant(const std::string& name) const {
    const auto it = constants_.find(name);
    if (it == constants_.end()) fail(file_, "node '" + name + "' has no weights in the manifest");
    return it->second;
  }
  bool is_constant(const std::string& name) const {
    return has_node(name) && node(name).at("op") == "Const" && constants_.count(name);
  }
  const fs::path& file() const { return file_; }

 private:
  // A shard named in the manifest: a plain relative path beside model.json.
  fs::path shard_path(const json& entry) const {
    if (!entry.is_string()) fail(file_, "weightsManifest paths must be strings, got " + shown(entry));
    const fs::path rel = entry.get<std::string>();
    bool ok = !rel.empty() && rel.is_relative();
    for (const auto& part : rel) ok = ok && part != "..";
    if (!ok) fail(file_, "weight shard path '" + entry.get<std::string>() + "' must be a file name beside model.json");
    const fs::path shard = file_.parent_path() / rel;
    std::error_code ec;
    if (!fs::is_regular_file(shard, ec)) fail(shard, "weight shard is missing or unreadable");
    return shard;
  }

  void read_weights() {
    const json& manifest = model_["weightsManifest"];
    if (!manifest.is_array()) fail(file_, "weightsManifest is not a list");
    for (const auto& group : manifest) {
      std::string bytes;
      for (const auto& p : group.at("paths")) {
        const fs::path shard = shard_path(p);
        std::ifstream in(shard, std::ios::binary);
        if (!in) fail(shard, "weight shard is missing or unreadable");
        bytes.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
        if (in.bad()) fail(shard, "read error");
      }
      std::size_t offset = 0;
      for (const auto& w : group.at("weights")) {
        const std::string name = w.at("name");
        Constant c;
        // Every dimension at least 1 and their product within what the shards
        // hold, so that no size below overflows or asks for more than the file.
        std::size_t count = 1;
        for (const auto& d : w.at("shape")) {
          const auto dim = d.is_number_integer() ? d.get<std::int64_t>() : -1;
          if (dim < 1) fail(file_, "weight '" + name + "' has a bad dimension " + shown(d));
          if (std::uint64_t(dim) > bytes.size() || (count *= std::size_t(dim)) > bytes.size())
            fail(file_, "weight shards end before weight '" + name + "' (corrupt or truncated shard)");
          c.shape.push_back(int(dim));
        }
        const std::string dtype = w.at("dtype");
        std::string stored = dtype;
        double scale = 1, min = 0;
        if (w.contains("quantization")) {
          const auto& q = w["quantization"];
          stored = q.at("dtype");
          if (q.contains("scale")) scale = q["scale"].get<double>();
          if (q.contains("min")) min = q["min"].get<double>();
        }
        const std::size_t width = (stored == "uint8" || stored == "bool") ? 1
                                  : (stored == "uint16" || stored == "float16") ? 2
                                  : (stored == "float32" || stored == "int32") ? 4
                                                                                : 0;
        if (!width) fail(file_, "weight '" + name + "' has unsupported dtype " + stored);
        if (count * width > bytes.size() - offset)
          fail(file_, "weight shards end before weight '" + name + "' (corrupt or truncated shard)");
        const unsigned char* p = reinterpret_cast<const unsigned char*>(bytes.data()) + offset;
        c.values.resize(count);
        for (std::size_t i = 0; i < count; ++i) {
          double v = 0;
          if (stored == "uint8") v = p[i] * scale + min;
          else if (stored == "bool") v = p[i];
          else if (stored == "uint16") {
            std::uint16_t q;
            std::memcpy(&q, p + 2 * i, 2);
            v = q * scale + min;
          } else if (stored == "float16") {
            std::uint16_t h;
            std::memcpy(&h, p + 2 * i, 2);
            v = half_to_float(h);
          } else if (stored == "int32") {
            std::int32_t q;
            std::memcpy(&q, p + 4 * i, 4);
            v = q;
          } else {
            float f;
            std::memcpy(&f, p + 4 * i, 4);
            v = f;
          }
          // float(v) of a double beyond float's range is undefined.
          if (std::isfinite(v) && std::abs(v) > double(std::numeric_limits<float>::max()))
            fail(file_, "weight '" + name + "' holds a value beyond float range (bad quantization scale or min)");
          c.values[i] = float(v);
        }
        offset += count * width;
        constants_[name] = std::move(c);
      }
    }
  }

  fs::path file_;
  json model_;
  std::map<std::string, const json*> nodes_;
  std::map<std::string, Constant> constants_;
};

std::string clean_input(std::string s) {
  const auto colon = s.find(':');
  if (colon != std::string::npos) s.resize(colon);
  return s;
}

std::vector<std::string> data_inputs(const json& node) {
  std::vector<std::string> out;
  if (node.contains("input"))
    for (const auto& i : node["input"]) {
      const std::string s = i.get<std::string>();
      if (!s.empty() && s[0] != '^') out.push_back(clean_input(s));
    }
  return out;
}

std::string attr_string(const json& node, const char* key) {
  if (!node.contains("attr") || !node["attr"].contains(key) || !node["attr"][key].contains("s")) return {};
  return base64_decode(node["attr"][key]["s"].get<std::string>());
}

std::vector<int> attr_ints(const json& node, const char* key) {
  std::vector<int> out;
  if (node.contains("attr") && node["attr"].contains(key) && node["attr"][key].contains("list") &&
      node["attr"][key]["list"].contains("i"))
    for (const auto& v : node["attr"][key]["list"]["i"]) {
      // tfjs writes int64 attributes as decimal strings.
      const std::string text = v.is_string() ? v.get<std::string>() : shown(v);
      char* end = nullptr;
      errno = 0;
      const long long value = std::strtoll(text.c_str(), &end, 10);
      if (text.empty() || *end || errno == ERANGE || value < INT_MIN || value > INT_MAX)
        throw Error("attribute " + std::string(key) + " holds " + shown(v) + ", not an integer");
      out.push_back(int(value));
    }
  return out;
}

std::vector<std::string> attr_strings(const json& node, const char* key) {
  std::vector<std::string> out;
  if (node.contains("attr") && node["attr"].contains(key) && node["attr"][key].contains("list") &&
      node["attr"][key]["list"].contains("s"))
    for (const auto& v : node["attr"][key]["list"]["s"]) out.push_back(base64_decode(v.get<std::string>()));
  return out;
}

// Pattern constants may be stored as float16 (1/6 -> 0.16663).
bool near(float a, float b) { return std::abs(a - b) <= 1e-3f * std::max(1.f, std::abs(b)); }

// Kernel sizes and strides beyond this are refused as corrupt.
constexpr int kMaxWindow = 1024;

// Graphs deeper than this are refused (the deepest real backbones have a few
// hundred layers); translation recurses once per layer, on a thread with a
// stack of kTranslationStackBytes (reserved, touched only as deep as used).
constexpr std::size_t kMaxDepth = 2000;
constexpr std::size_t kTranslationStackBytes = std::size_t(256) << 20;

// in[k], or an error naming the node when it has fewer inputs.
const std::string& arg(const std::vector<std::string>& in, std::size_t k, const std::string& name, const fs::path& file) {
  if (k >= in.size()) fail(file, "node '" + name + "' has " + std::to_string(in.size()) + " inputs, needs more");
  return in[k];
}

class Translator {
 public:
  Translator(const TfjsReader& r, const std::vector<std::string>& outputs) : r_(r) {
    // The subgraph the outputs need, and how often each node is read in it
    // (a work list, not recursion: a file may chain any number of nodes).
    std::vector<std::string> todo;
    for (const auto& o : outputs) {
      todo.push_back(o);
      protected_.insert(o);
    }
    while (!todo.empty()) {
      const std::string name = todo.back();
      todo.pop_back();
      if (!needed_.insert(name).second) continue;
      for (const auto& in : data_inputs(r_.node(name))) {
        ++consumers_[in];
        todo.push_back(in);
      }
    }
  }

  int emit(const std::string& name) {
    const auto it = emitted_.find(name);
    if (it != emitted_.end()) return it->second;
    // Translation recurses along the inputs: refuse cycles and chains deeper
    // than any real network (and than the stack).
    if (!in_progress_.insert(name).second) unsupported(name, "the graph has a cycle through this node");
    if (in_progress_.size() > kMaxDepth)
      unsupported(name, "the graph is deeper than " + std::to_string(kMaxDepth) + " layers");
    const int id = translate(name);
    in_progress_.erase(name);
    emitted_[name] = id;
    return id;
  }

  Graph graph;

 private:
  [[noreturn]] void unsupported(const std::string& name, const std::string& why) const {
    fail(r_.file(), "node '" + name + "': " + why);
  }

  const json& node(const std::string& name) const { return r_.node(name); }
  std::string op(const std::string& name) const { return node(name).at("op"); }

  // The scalar value of a Const input, if it is one.
  std::optional<float> scalar(const std::string& name) const {
    if (!r_.is_constant(name)) return std::nullopt;
    const auto& c = r_.constant(name);
    if (c.values.size() != 1) return std::nullopt;
    return c.values[0];
  }

  // (other operand, scalar) of a binary node with one scalar Const operand.
  std::optional<std::pair<std::string, float>> with_scalar(const std::string& name) const {
    const auto in = data_inputs(node(name));
    if (in.size() != 2) return std::nullopt;
    if (auto s = scalar(in[1])) return std::make_pair(in[0], *s);
    if (auto s = scalar(in[0])) return std::make_pair(in[1], *s);
    return std::nullopt;
  }

  // name == Relu6(Add(y, 3)) -> y
  std::optional<std::string> relu6_of_plus3(const std::string& name) const {
    if (op(name) != "Relu6") return std::nullopt;
    const std::string add = arg(data_inputs(node(name)), 0, name, r_.file());
    if (op(add) != "Add" && op(add) != "AddV2") return std::nullopt;
    const auto ws = with_scalar(add);
    if (!ws || !near(ws->second, 3.f)) return std::nullopt;
    return ws->first;
  }

  // Applies an activation to node x (TF name tf_x), folding it into the
  // convolution that produced x when nothing else reads that convolution.
  int activate(int x, const std::string& tf_x, Activation a, const std::string& name, int allowed_readers = 1,
               float hard_scale = 1.f / 6.f) {
    Node& n = graph.nodes()[x];
    if (n.kind == OpKind::kConv && n.conv.activation == Activation::kNone && !protected_.count(tf_x) &&
        consumers_[tf_x] <= allowed_readers) {
      n.conv.activation = a;
      n.conv.hard_scale = hard_scale;
      n.name = name;
      return x;
    }
    return graph.add_activation(name, x, a, hard_scale);
  }

  Window window_of(const std::string& name, int kh, int kw) const {
    const json& n = node(name);
    const auto strides = attr_ints(n, "strides");
    const auto dil = attr_ints(n, "dilations");
    for (int d : dil)
      if (d != 1) unsupported(name, "dilated convolution");
    const std::string padding = attr_string(n, "padding");
    const std::string format = attr_string(n, "data_format");
    if (!format.empty() && format != "NHWC") unsupported(name, "data format " + format);
    Window w;
    w.kh = kh, w.kw = kw;
    w.sh = strides.size() == 4 ? strides[1] : 1;
    w.sw = strides.size() == 4 ? strides[2] : 1;
    for (int v : {w.kh, w.kw, w.sh, w.sw})
      if (v < 1 || v > kMaxWindow) unsupported(name, "window or stride " + std::to_string(v) + " (1 to 1024 expected)");
    if (padding == "SAME") w.same = true;
    else if (padding != "VALID") unsupported(name, "padding " + padding);
    return w;
  }

  int translate(const std::string& name) {
    const json& n = node(name);
    const std::string kind = n.at("op");
    const auto in = data_inputs(n);
    if (kind == "Placeholder") return graph.add_input(name, 3);
    if (kind == "Identity" || kind == "Squeeze") return emit(arg(in, 0, name, r_.file()));
    if (kind == "_FusedConv2D" || kind == "Conv2D" || kind == "FusedDepthwiseConv2dNative" ||
        kind == "DepthwiseConv2dNative")
      return conv(name, n, in, kind.find("Depthwise") != std::string::npos);
    if (kind == "_FusedMatMul" || kind == "MatMul") return matmul(name, n, in);
    if (kind == "Relu" || kind == "Relu6") {
      const int x = emit(arg(in, 0, name, r_.file()));
      return activate(x, arg(in, 0, name, r_.file()), kind == "Relu" ? Activation::kRelu : Activation::kRelu6, name);
    }
    if (kind == "Mul") return mul(name, in);
    if (kind == "Add" || kind == "AddV2" || kind == "Sub" || kind == "RealDiv") {
      if (auto ws = with_scalar(name)) {
        const bool scalar_first = scalar(arg(in, 0, name, r_.file())).has_value();
        const int x = emit(ws->first);
        const float c = ws->second;
        if (kind == "Add" || kind == "AddV2") return graph.add_affine(name, x, 1.f, c);
        if (kind == "Sub") return scalar_first ? graph.add_affine(name, x, -1.f, c) : graph.add_affine(name, x, 1.f, -c);
        if (!scalar_first) {
          if (c == 0.f) unsupported(name, "division by zero");
          return graph.add_affine(name, x, 1.f / c, 0.f);
        }
        unsupported(name, "division by a tensor");
      }
      if (kind == "Add" || kind == "AddV2") return graph.add_add(name, emit(arg(in, 0, name, r_.file())), emit(arg(in, 1, name, r_.file())));
      unsupported(name, kind + " of two tensors");
    }
    if (kind == "Mean") {
      const auto& axes = r_.constant(arg(in, 1, name, r_.file())).values;
      if (axes.size() != 2 || axes[0] != 1.f || axes[1] != 2.f) unsupported(name, "Mean over axes other than H, W");
      const int id = graph.add_global_avg_pool(name, emit(arg(in, 0, name, r_.file())));
      global_.insert(id);
      return id;
    }
    if (kind == "AvgPool" || kind == "MaxPool") {
      const auto k = attr_ints(n, "ksize");
      if (k.size() != 4) unsupported(name, "pooling without ksize");
      const Window w = window_of(name, k[1], k[2]);
      const int x = emit(arg(in, 0, name, r_.file()));
      return kind == "AvgPool" ? graph.add_avg_pool(name, x, w) : graph.add_max_pool(name, x, w);
    }
    if (kind == "Softmax") return graph.add_softmax(name, emit(arg(in, 0, name, r_.file())));
    unsupported(name, "op " + kind + " is not supported");
  }

  int conv(const std::string& name, const json& n, const std::vector<std::string>& in, bool depthwise) {
    const Constant& w = r_.constant(arg(in, 1, name, r_.file()));
    if (w.shape.size() != 4) unsupported(name, "filter is not 4-D");
    const int kh = w.shape[0], kw = w.shape[1], cin = w.shape[2], mult = w.shape[3];
    ConvParams p;
    p.window = window_of(name, kh, kw);
    p.cin = cin;
    p.cout = depthwise ? cin * mult : mult;
    p.groups = depthwise ? cin : 1;
    p.weights.resize(w.values.size());
    if (depthwise) {  // [kh][kw][c][m] -> [c*mult+m][1][kh][kw]
      for (int y = 0; y < kh; ++y)
        for (int x = 0; x < kw; ++x)
          for (int c = 0; c < cin; ++c)
            for (int m = 0; m < mult; ++m)
              p.weights[(std::size_t(c * mult + m) * kh + y) * kw + x] = w.values[((std::size_t(y) * kw + x) * cin + c) * mult + m];
    } else {  // HWIO -> OIHW
      for (int y = 0; y < kh; ++y)
        for (int x = 0; x < kw; ++x)
          for (int i = 0; i < cin; ++i)
            for (int o = 0; o < p.cout; ++o)
              p.weights[((std::size_t(o) * cin + i) * kh + y) * kw + x] = w.values[((std::size_t(y) * kw + x) * cin + i) * p.cout + o];
    }
    apply_fused_ops(name, n, in, p);
    const int x = emit(arg(in, 0, name, r_.file()));
    const int id = graph.add_conv(name, x, std::move(p));
    if (global_.count(x) && kh == 1 && kw == 1) global_.insert(id);
    return id;
  }

  void apply_fused_ops(const std::string& name, const json& n, const std::vector<std::string>& in, ConvParams& p) {
    const auto ops = attr_strings(n, "fused_ops");
    for (std::size_t i = 0; i < ops.size(); ++i) {
      if (ops[i] == "BiasAdd") {
        p.bias = r_.constant(arg(in, 2, name, r_.file())).values;
        if (int(p.bias.size()) != p.cout) unsupported(name, "bias size does not match the output channels");
      } else if (ops[i] == "Relu") {
        p.activation = Activation::kRelu;
      } else if (ops[i] == "Relu6") {
        p.activation = Activation::kRelu6;
      } else {
        unsupported(name, "fused op " + ops[i]);
      }
    }
  }

  int matmul(const std::string& name, const json& n, const std::vector<std::string>& in) {
    const Constant& w = r_.constant(arg(in, 1, name, r_.file()));
    if (w.shape.size() != 2) unsupported(name, "matrix is not 2-D");
    if (n.contains("attr") && n["attr"].contains("transpose_b") && n["attr"]["transpose_b"].value("b", false))
      unsupported(name, "transposed matrix");
    ConvParams p;
    p.cin = w.shape[0], p.cout = w.shape[1];
    p.weights.resize(w.values.size());
    for (int i = 0; i < p.cin; ++i)
      for (int o = 0; o < p.cout; ++o) p.weights[std::size_t(o) * p.cin + i] = w.values[std::size_t(i) * p.cout + o];
    apply_fused_ops(name, n, in, p);
    return graph.add_conv(name, emit(arg(in, 0, name, r_.file())), std::move(p));
  }

  int mul(const std::string& name, const std::vector<std::string>& in) {
    // Hard-swish written out: Mul(Mul(x, 1/6), Relu6(Add(x, 3))).
    for (int first = 0; first < 2; ++first) {
      const std::string& a = arg(in, first, name, r_.file());
      const std::string& b = arg(in, 1 - first, name, r_.file());
      if (op(a) != "Mul") continue;
      const auto sixth = with_scalar(a);
      const auto plus3 = relu6_of_plus3(b);
      if (sixth && near(sixth->second, 1.f / 6.f) && plus3 && *plus3 == sixth->first)
        return activate(emit(sixth->first), sixth->first, Activation::kHardSwish, name, 2, sixth->second);
    }
    if (auto ws = with_scalar(name)) {
      // Hard-sigmoid written out: Mul(Relu6(Add(y, 3)), 1/6).
      if (near(ws->second, 1.f / 6.f))
        if (auto y = relu6_of_plus3(ws->first)) {
          const int x = emit(*y);
          const int id = activate(x, *y, Activation::kHardSigmoid, name, 1, ws->second);
          if (global_.count(x)) global_.insert(id);
          return id;
        }
      const int x = emit(ws->first);
      const int id = graph.add_affine(name, x, ws->second, 0.f);
      if (global_.count(x)) global_.insert(id);
      return id;
    }
    // Channel scaling (squeeze-excite): one operand is a 1x1xC gate.
    const int a = emit(arg(in, 0, name, r_.file())), b = emit(arg(in, 1, name, r_.file()));
    if (global_.count(a) && !global_.count(b)) return graph.add_mul(name, b, a);
    if (global_.count(b) && !global_.count(a)) return graph.add_mul(name, a, b);
    unsupported(name, "elementwise product of two feature maps");
  }

  const TfjsReader& r_;
  std::set<std::string> needed_, protected_, in_progress_;
  std::map<std::string, int> consumers_;
  std::map<std::string, int> emitted_;
  std::set<int> global_;  // nodes whose output is 1x1 spatially
};

}  // namespace

static ImportedGraph import_tfjs_graph(const fs::path& model_json, const std::vector<std::string>& outputs) {
  const TfjsReader reader(model_json);
  std::vector<std::string> full;
  for (const auto& suffix : outputs) {
    std::string match;
    for (const auto& [name, node] : reader.nodes()) {
      (void)node;
      if (name.size() >= suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0 &&
          (name.size() == suffix.size() || name[name.size() - suffix.size() - 1] == '/'))
        match = name;
    }
    if (match.empty()) fail(model_json, "graph has no node ending in '" + suffix + "'");
    full.push_back(match);
  }
  Translator t(reader, full);
  ImportedGraph out;
  // Translation recurses once per layer along the inputs, up to kMaxDepth
  // levels: give it a stack that holds them in any build.
  call_with_stack(kTranslationStackBytes, [&] {
    for (const auto& name : full) out.outputs.push_back(t.emit(name));
  });
  out.graph = std::move(t.graph);
  return out;
}


ImportedGraph import_tfjs(const fs::path& model_json, const std::vector<std::string>& outputs) {
  // A field of the wrong JSON type, and the graph's own checks, become errors
  // naming the model file.
  try {
    return import_tfjs_graph(model_json, outputs);
  } catch (const json::exception& e) {
    fail(model_json, std::string("unexpected model.json content: ") + e.what());
  } catch (const Error& e) {
    // Node, op and dtype names come from the file: keep the message one line.
    std::string msg = e.what();
    for (char& c : msg)
      if ((unsigned char)c < 0x20 || c == 0x7f) c = '?';
    const fs::path folder = model_json.parent_path();
    if (msg.rfind((folder.empty() ? model_json : folder).string(), 0) == 0) throw Error(msg);
    fail(model_json, msg);
  }
}

}  // namespace ilnet::nn
