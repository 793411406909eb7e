// MatConvNet simplenn .mat files, read with libmatio.
#include <matio.h>

#include <memory>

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

std::string char_field(matvar_t* s, const char* field) {
  matvar_t* v = Mat_VarGetStructFieldByName(s, field, 0);
  if (!v || v->class_type != MAT_C_CHAR || !v->data) return {};
  std::string out;
  const std::size_t n = v->nbytes / (v->data_size ? v->data_size : 1);
  for (std::size_t i = 0; i < n; ++i) {
    if (v->data_size == 2) out.push_back(char(static_cast<const unsigned short*>(v->data)[i]));
    else out.push_back(static_cast<const char*>(v->data)[i]);
  }
  return out;
}

// A single or double array as floats, with its dims.
std::vector<float> numeric(matvar_t* v, std::vector<std::size_t>& dims, const std::filesystem::path& file,
                           const std::string& what) {
  if (!v || !v->data || (v->class_type != MAT_C_SINGLE && v->class_type != MAT_C_DOUBLE))
    fail(file, what + " is not a single or double array");
  dims.assign(v->dims, v->dims + v->rank);
  std::size_t n = 1;
  for (auto d : dims) n *= d;
  std::vector<float> out(n);
  for (std::size_t i = 0; i < n; ++i)
    out[i] = v->class_type == MAT_C_SINGLE ? static_cast<const float*>(v->data)[i]
                                           : float(static_cast<const double*>(v->data)[i]);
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

}  // namespace

VggmWeights read_matconvnet_vggm(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) fail(file, "no such model file");
  std::unique_ptr<mat_t, MatCloser> mat(Mat_Open(file.c_str(), MAT_ACC_RDONLY));
  if (!mat) fail(file, "is not a readable MATLAB .mat file");
  std::unique_ptr<matvar_t, VarFreer> layers(Mat_VarRead(mat.get(), "layers"));
  if (!layers || layers->class_type != MAT_C_CELL) fail(file, "has no 'layers' cell array (not a MatConvNet simplenn model)");
  const std::size_t count = layers->nbytes / layers->data_size;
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
