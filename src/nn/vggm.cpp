// VGG-M conv1-3 as MDNet uses it (paper IV.A).

#include "models.hpp"

namespace ilnet::nn {

namespace {

Window square(int k, int s) {
  Window w;
  w.kh = w.kw = k, w.sh = w.sw = s;
  return w;
}

void set_geometry(ConvParams& p, int k, int stride, int cin, int cout) {
  p.window = square(k, stride), p.cin = cin, p.cout = cout, p.groups = 1, p.activation = Activation::kRelu;
}

}  // namespace

std::shared_ptr<GraphModel> make_vggm(VggmWeights w, const std::string& source) {
  set_geometry(w.conv1, 7, 2, 3, 96);
  set_geometry(w.conv2, 5, 2, 96, 256);
  set_geometry(w.conv3, 3, 1, 256, 512);
  Graph g;
  int x = g.add_input("data", 3);
  x = g.add_conv("conv1", x, std::move(w.conv1));
  x = g.add_lrn("norm1", x, LrnParams{5, 2.f, 1e-4f, 0.75f});
  x = g.add_max_pool("pool1", x, square(3, 2));
  x = g.add_conv("conv2", x, std::move(w.conv2));
  x = g.add_lrn("norm2", x, LrnParams{5, 2.f, 1e-4f, 0.75f});
  x = g.add_max_pool("pool2", x, square(3, 2));
  const int conv3 = g.add_conv("conv3", x, std::move(w.conv3));
  BackboneInfo info;
  info.name = "vggm";
  info.description = "VGG-M conv1-3 (MatConvNet imagenet-vgg-m), MDNet geometry, input RGB - 128";
  info.source = source;
  info.stride = 16;
  info.valid_padding = true;
  return GraphModel::create(info, std::move(g), conv3, InputFormat{true, 128.f, 1.f});
}

}  // namespace ilnet::nn
