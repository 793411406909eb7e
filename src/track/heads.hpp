#pragma once
// The online-trained heads of MDNet / ILNET (paper IV.A): fully connected
// in -> 512 -> 512 -> K with ReLU, dropout 0.5 while training, softmax.
// fc4-6 (K = 2) score object vs background, fc7-9 (K = 5) say where the
// target sits in a patch. Trained by SGD with momentum on softmax
// cross-entropy summed over the mini-batch, as MDNet does.
#include <cstdint>
#include <random>
#include <vector>

namespace ilnet::track {

struct SgdParams {
  float learning_rate = 5e-4f;  // MDNet's lr_init (lr_update 1e-3 online)
  float last_layer_multiplier = 10.f;  // MDNet: fc6 learns 10x faster
  float momentum = 0.9f;
  float weight_decay = 5e-4f;
  float gradient_clip = 10.f;  // on the gradient's global L2 norm, as py-MDNet
};

// Not thread-safe: one instance per tracker.
class Mlp {
 public:
  // He-initialised hidden layers, N(0, 0.01) last layer, zero biases.
  Mlp(int inputs, int classes, std::uint64_t seed, int hidden = 512);

  int inputs() const { return layers_[0].in; }
  int classes() const { return layers_[2].out; }

  // Logits of n samples (rows of x, n x inputs) into out (n x classes).
  void logits(const float* x, int n, float* out) const;
  // Softmax probability of class `k` for each of n samples.
  std::vector<float> probability(const float* x, int n, int k) const;
  // Logit of class `k` minus the largest other logit: ranks samples where
  // probabilities have saturated to 1 in float (MDNet ranks by raw score).
  std::vector<float> margin(const float* x, int n, int k) const;

  // One SGD step on a mini-batch; returns the summed cross-entropy loss
  // before the step. Dropout masks come from the instance's seeded generator.
  float train_step(const float* x, const int* labels, int n, const SgdParams& params);

  // Summed cross-entropy and the gradient of every parameter (no dropout):
  // what train_step descends, for the gradient check.
  float loss_and_gradient(const float* x, const int* labels, int n, std::vector<std::vector<float>>& grads) const;
  // Parameters in the order of the gradients: W4, b4, W5, b5, W6, b6.
  std::vector<std::vector<float>*> parameters();

 private:
  struct Layer {
    int in, out;
    std::vector<float> w, b, vw, vb;  // weights out x in, biases, momentum buffers
  };
  float forward_backward(const float* x, const int* labels, int n, bool dropout,
                         std::vector<std::vector<float>>* grads);
  Layer layers_[3];
  std::mt19937_64 rng_;
  // Scratch buffers kept between steps: fresh megabyte allocations cost page
  // faults that dwarf the arithmetic.
  std::vector<float> h1_, h2_, z_, dz_, dh1_, dh2_, m1_, m2_;
  mutable std::vector<float> eval_h1_, eval_h2_, eval_z_;
  std::vector<std::vector<float>> grads_;
};

}  // namespace ilnet::track
