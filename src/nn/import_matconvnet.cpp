// MatConvNet simplenn .mat files, read with libmatio.
#include <matio.h>
#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <optional>

#include "ilnet/error.hpp"
#include "models.hpp"

namespace ilnet::nn {

namespace {

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};

// Elements of a variable by its dims, or nothing when their product overflows
// or exceeds what matio holds in memory for it.
std::optional<std::size_t> element_count(const matvar_t* v) {
  if (!v || v->rank < 0 || (v->rank > 0 && !v->dims)) return std::nullopt;
  std::size_t n = 1;
  for (int i = 0; i < v->rank; ++i) {
    if (v->dims[i] && n > std::numeric_limits<std::size_t>::max() / v->dims[i]) return std::nullopt;
    n *= v->dims[i];
  }
  if (!v->data_size || n > v->nbytes / std::size_t(v->data_size)) return std::nullopt;
  return n;
}

std::string char_field(matvar_t* s, const char* field) {
  matvar_t* v = Mat_VarGetStructFieldByName(s, field, 0);
  if (!v || v->class_type != MAT_C_CHAR || !v->data || v->isComplex) return {};
  const auto n = element_count(v);
  if (!n || (v->data_size != 1 && v->data_size != 2)) return {};
  std::string out;
  for (std::size_t i = 0; i < *n; ++i) {
    if (v->data_size == 2) out.push_back(char(static_cast<const unsigned short*>(v->data)[i]));
    else out.push_back(static_cast<const char*>(v->data)[i]);
  }
  return out;
}

// A single or double array as floats, with its dims.
std::vector<float> numeric(matvar_t* v, std::vector<std::size_t>& dims, const std::filesystem::path& file,
                           const std::string& what) {
  if (!v || !v->data || v->isComplex || v->isLogical || (v->class_type != MAT_C_SINGLE && v->class_type != MAT_C_DOUBLE))
    fail(file, what + " is not a real single or double array");
  const std::size_t width = v->class_type == MAT_C_SINGLE ? sizeof(float) : sizeof(double);
  const auto n = element_count(v);
  if (!n || std::size_t(v->data_size) != width) fail(file, what + ": its dimensions do not match its data");
  dims.assign(v->dims, v->dims + v->rank);
  std::vector<float> out(*n);
  for (std::size_t i = 0; i < *n; ++i) {
    if (v->class_type == MAT_C_SINGLE) {
      out[i] = static_cast<const float*>(v->data)[i];
    } else {
      const double d = static_cast<const double*>(v->data)[i];
      // float(d) of a double beyond float's range is undefined.
      if (std::isfinite(d) && std::abs(d) > double(std::numeric_limits<float>::max()))
        fail(file, what + " hold a value beyond float range");
      out[i] = float(d);
    }
  }
  return out;
}

// W (h x w x cin x cout, column-major) and b -> OIHW weights and bias.
ConvParams conv_from(matvar_t* layer, const std::filesystem::path& file, const std::string& name, int k, int cin,
                     int cout) {
  matvar_t* weights = Mat_VarGetStructFieldByName(layer, "weights", 0);
  matvar_t *w_var = nullptr, *b_var = nullptr;
  if (weights && weights->class_type == MAT_C_CELL) {
    w_var = Mat_VarGetCell(weights, 0);
    b_var = Mat_VarGetCell(weights, 1);
  } else {  // older MatConvNet: separate filters / biases fields
    w_var = Mat_VarGetStructFieldByName(layer, "filters", 0);
    b_var = Mat_VarGetStructFieldByName(layer, "biases", 0);
  }
  std::vector<std::size_t> wd, bd;
  const std::vector<float> w = numeric(w_var, wd, file, "layer " + name + " weights");
  const std::vector<float> b = numeric(b_var, bd, file, "layer " + name + " biases");
  while (wd.size() < 4) wd.push_back(1);
  if (wd[0] != std::size_t(k) || wd[1] != std::size_t(k) || wd[2] != std::size_t(cin) || wd[3] != std::size_t(cout))
    fail(file, "layer " + name + " weights are " + std::to_string(wd[0]) + "x" + std::to_string(wd[1]) + "x" +
                   std::to_string(wd[2]) + "x" + std::to_string(wd[3]) + ", VGG-M needs " + std::to_string(k) + "x" +
                   std::to_string(k) + "x" + std::to_string(cin) + "x" + std::to_string(cout));
  if (b.size() != std::size_t(cout)) fail(file, "layer " + name + " has " + std::to_string(b.size()) + " biases");
  ConvParams p;
  p.weights.resize(w.size());
  for (int o = 0; o < cout; ++o)
    for (int i = 0; i < cin; ++i)
      for (int y = 0; y < k; ++y)
        for (int x = 0; x < k; ++x)
          p.weights[((std::size_t(o) * cin + i) * k + y) * k + x] = w[y + std::size_t(k) * (x + std::size_t(k) * (i + std::size_t(cin) * o))];
  p.bias = b;
  return p;
}

// ---- MATLAB level-5 structure ---------------------------------------------
//
// libmatio allocates what a file's tags and dimensions declare before it
// reads the data, so a few corrupt bytes could ask for gigabytes (or recurse
// without end). Before handing a file to it we walk the structure ourselves:
// every data element fits inside what holds it, compressed elements inflate
// to exactly one element, numeric and character arrays hold the data their
// dimensions declare, cells and structs no more members than bytes. Level 7.3
// files (HDF5) are left to libmatio.

class Mat5Checker {
 public:
  Mat5Checker(const std::filesystem::path& file, bool swap) : file_(file), swap_(swap) {}

  // The data elements of a whole file or of an inflated element.
  void elements(const std::uint8_t* p, std::size_t n, int depth, bool top) {
    std::size_t pos = 0;
    while (pos < n) {
      const Element e = element(p, n, pos);
      if (e.type == kMiCompressed && top) {
        const std::string inflated = inflate(e.data, e.size);
        const auto* q = reinterpret_cast<const std::uint8_t*>(inflated.data());
        std::size_t inner = 0;
        const Element m = element(q, inflated.size(), inner);
        if (m.type != kMiMatrix || inner != inflated.size())
          bad("a compressed variable does not inflate to one array");
        matrix(m.data, m.size, depth);
      } else if (e.type == kMiMatrix) {
        matrix(e.data, e.size, depth);
      } else if (top) {
        bad("top-level data element of type " + std::to_string(e.type) + " (expected an array)");
      }
    }
  }

 private:
  static constexpr std::uint32_t kMiInt8 = 1, kMiUint8 = 2, kMiInt16 = 3, kMiUint16 = 4, kMiInt32 = 5,
                                 kMiUint32 = 6, kMiSingle = 7, kMiDouble = 9, kMiInt64 = 12, kMiUint64 = 13,
                                 kMiMatrix = 14, kMiCompressed = 15, kMiUtf8 = 16, kMiUtf16 = 17, kMiUtf32 = 18;
  static constexpr int kMaxDepth = 32;

  struct Element {
    std::uint32_t type;
    const std::uint8_t* data;
    std::size_t size;
  };

  [[noreturn]] void bad(const std::string& what) const { fail(file_, "corrupt .mat file: " + what); }

  std::uint32_t u32(const std::uint8_t* p) const {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return swap_ ? __builtin_bswap32(v) : v;
  }

  // The element at `pos` of n bytes; advances pos past it and its padding.
  Element element(const std::uint8_t* p, std::size_t n, std::size_t& pos) const {
    if (n - pos < 8) bad("a data element's tag is cut off");
    const std::uint32_t first = u32(p + pos);
    if (first >> 16) {  // small element: type and size in one word, data in the next
      const std::size_t size = first >> 16;
      if (size > 4) bad("a small data element claims " + std::to_string(size) + " bytes");
      const Element e{first & 0xffff, p + pos + 4, size};
      pos += 8;
      return e;
    }
    const std::size_t size = u32(p + pos + 4);
    if (size > n - pos - 8) bad("a data element of " + std::to_string(size) + " bytes runs past its end");
    const Element e{first, p + pos + 8, size};
    pos += 8 + size;
    if (first != kMiCompressed) pos += std::min((8 - size % 8) % 8, n - pos);  // padding to 8 bytes
    return e;
  }

  static std::size_t width(std::uint32_t type) {
    switch (type) {
      case kMiInt8: case kMiUint8: case kMiUtf8: return 1;
      case kMiInt16: case kMiUint16: case kMiUtf16: return 2;
      case kMiInt32: case kMiUint32: case kMiSingle: case kMiUtf32: return 4;
      case kMiDouble: case kMiInt64: case kMiUint64: return 8;
      default: return 0;
    }
  }

  // The inside of an miMATRIX element.
  void matrix(const std::uint8_t* p, std::size_t n, int depth) {
    if (depth > kMaxDepth) bad("arrays nested deeper than " + std::to_string(kMaxDepth));
    if (n == 0) return;  // an empty cell member
    std::size_t pos = 0;
    const Element flags = element(p, n, pos);
    if (flags.type != kMiUint32 || flags.size != 8) bad("an array without its flags");
    const int mx_class = int(u32(flags.data) & 0xff);
    const bool complex = u32(flags.data) & 0x800;
    const Element dims = element(p, n, pos);
    if (dims.type != kMiInt32 || dims.size < 8 || dims.size % 4) bad("an array without its dimensions");
    std::size_t count = 1;
    for (std::size_t i = 0; i < dims.size; i += 4) {
      const std::int32_t d = std::int32_t(u32(dims.data + i));
      if (d < 0) bad("a negative array dimension");
      if (d && count > std::numeric_limits<std::size_t>::max() / std::size_t(d)) bad("array dimensions overflow");
      count *= std::size_t(d);
    }
    const Element name = element(p, n, pos);
    if (name.type != kMiInt8) bad("an array without its name");
    switch (mx_class) {
      case 1: {  // cell: count arrays
        if (count > (n - pos) / 8) bad("a cell array with more members than bytes");
        for (std::size_t i = 0; i < count; ++i) {
          const Element m = element(p, n, pos);
          if (m.type != kMiMatrix) bad("a cell member that is not an array");
          matrix(m.data, m.size, depth + 1);
        }
        return;
      }
      case 2: case 3: {  // struct, object: field names, then count x fields arrays
        if (mx_class == 3 && element(p, n, pos).type != kMiInt8) bad("an object without its class name");
        const Element len = element(p, n, pos);
        if (len.type != kMiInt32 || len.size != 4) bad("a struct without its field name length");
        const std::size_t name_len = u32(len.data);
        const Element names = element(p, n, pos);
        if (names.type != kMiInt8 || name_len == 0 || name_len > 64 || names.size % name_len)
          bad("a struct with corrupt field names");
        const std::size_t fields = names.size / name_len;
        if (fields && count > (n - pos) / 8 / fields) bad("a struct with more fields than bytes");
        for (std::size_t i = 0; i < count * fields; ++i) {
          const Element m = element(p, n, pos);
          if (m.type != kMiMatrix) bad("a struct field that is not an array");
          matrix(m.data, m.size, depth + 1);
        }
        return;
      }
      case 4: case 6: case 7: case 8: case 9: case 10: case 11: case 12: case 13: case 14: case 15: {
        // char and numeric: the real (and imaginary) part hold `count` values
        // (UTF-8 text may take more bytes than characters)
        for (int part = 0; part < (complex ? 2 : 1); ++part) {
          const Element data = element(p, n, pos);
          const std::size_t w = width(data.type);
          const bool text = mx_class == 4 && data.type == kMiUtf8;
          if (!w || data.size % w || (text ? count > data.size : data.size / w != count))
            bad("an array whose data does not match its dimensions");
        }
        return;
      }
      default:
        bad("unsupported MATLAB array class " + std::to_string(mx_class));
    }
  }

  std::string inflate(const std::uint8_t* p, std::size_t n) const {
    // zlib inflates at most ~1032:1; past that the stream is corrupt.
    const std::size_t limit = n * 1040 + 4096;
    z_stream z{};
    if (inflateInit(&z) != Z_OK) bad("zlib cannot start");
    std::string out;
    z.next_in = const_cast<Bytef*>(p);
    z.avail_in = uInt(n);
    int rc = Z_OK;
    char buf[65536];
    while (rc == Z_OK) {
      z.next_out = reinterpret_cast<Bytef*>(buf);
      z.avail_out = sizeof buf;
      rc = ::inflate(&z, Z_NO_FLUSH);
      out.append(buf, sizeof buf - z.avail_out);
      if (out.size() > limit) rc = Z_DATA_ERROR;
      if (rc == Z_OK && z.avail_in == 0 && z.avail_out != 0) rc = Z_BUF_ERROR;
    }
    inflateEnd(&z);
    if (rc != Z_STREAM_END) bad("a compressed variable does not inflate");
    return out;
  }

  std::filesystem::path file_;
  bool swap_;
};

void check_mat5(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, "cannot be opened for reading");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < 128) fail(file, "is not a MATLAB .mat file (shorter than its 128-byte header)");
  const std::string endian = bytes.substr(126, 2);
  if (endian != "IM" && endian != "MI") fail(file, "is not a MATLAB level 5 .mat file (no endian mark)");
  const bool swap = endian == "MI";
  const unsigned version = swap ? (unsigned char)bytes[124] << 8 | (unsigned char)bytes[125]
                                : (unsigned char)bytes[125] << 8 | (unsigned char)bytes[124];
  if (version == 0x0200) return;  // 7.3: an HDF5 file
  if (version != 0x0100) fail(file, "is not a MATLAB level 5 .mat file (version " + std::to_string(version) + ")");
  Mat5Checker(file, swap).elements(reinterpret_cast<const std::uint8_t*>(bytes.data()) + 128, bytes.size() - 128, 0, true);
}

}  // namespace

VggmWeights read_matconvnet_vggm(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) fail(file, "no such model file");
  check_mat5(file);
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(file.c_str(), MAT_ACC_RDONLY));
  if (!mat) fail(file, "is not a readable MATLAB .mat file");
  std::unique_ptr<matvar_t, VarFreer> layers(Mat_VarRead(mat.get(), "layers"));
  if (!layers || layers->class_type != MAT_C_CELL) fail(file, "has no 'layers' cell array (not a MatConvNet simplenn model)");
  const auto cells = element_count(layers.get());
  if (!cells || std::size_t(layers->data_size) != sizeof(matvar_t*) || !layers->data)
    fail(file, "'layers' cell array is corrupt");
  const std::size_t count = *cells;
  std::vector<matvar_t*> convs;
  for (std::size_t i = 0; i < count && convs.size() < 3; ++i) {
    matvar_t* layer = Mat_VarGetCell(layers.get(), int(i));
    if (layer && layer->class_type == MAT_C_STRUCT && char_field(layer, "type") == "conv") convs.push_back(layer);
  }
  if (convs.size() < 3) fail(file, "has fewer than three conv layers");
  VggmWeights w;
  w.conv1 = conv_from(convs[0], file, "conv1", 7, 3, 96);
  w.conv2 = conv_from(convs[1], file, "conv2", 5, 96, 256);
  w.conv3 = conv_from(convs[2], file, "conv3", 3, 256, 512);
  return w;
}

}  // namespace ilnet::nn
