// Random weights for tests and benchmarks (the ilnet_testing library; not shipped).
#include <cmath>
#include <random>

#include "reference.hpp"

namespace ilnet::nn {

VggmWeights random_vggm_weights(unsigned seed) {
  std::mt19937 rng(seed);
  VggmWeights w;
  auto fill = [&](ConvParams& p, int k, int cin, int cout) {
    std::normal_distribution<float> d(0.f, std::sqrt(2.f / (k * k * cin)));
    p.weights.resize(std::size_t(cout) * cin * k * k);
    for (float& v : p.weights) v = d(rng);
    p.bias.assign(cout, 0.1f);
  };
  fill(w.conv1, 7, 3, 96);
  fill(w.conv2, 5, 96, 256);
  fill(w.conv3, 3, 256, 512);
  return w;
}

}  // namespace ilnet::nn
