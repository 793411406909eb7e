#pragma once
// The online-trained heads of MDNet / ILNET (paper IV.A): fully connected
// in -> 512 -> 512 -> K with ReLU, dropout 0.5 while training, softmax.
// fc4-6 (K = 2) score object vs background, fc7-9 (K = 5) say where the
// target sits in a patch. Trained by SGD with momentum on softmax
// cross-entropy summed over the mini-batch, as MDNet does.
//
// The products run as oneDNN matmul primitives (bias and ReLU fused), cached
// per batch size; ranking_margin() runs in bfloat16 where the CPU has it, and
// so may the training step's first layer (set_bf16_training()).
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "ilnet/tracker_params.hpp"

namespace ilnet::track {


// Not thread-safe: one instance per tracker (instances may run in parallel).
class Mlp {
 public:
  // Initialised as reset(seed) says. Requires inputs, classes, hidden >= 1.
  Mlp(int inputs, int classes, std::uint64_t seed, int hidden = 512);
  // He-initialised hidden layers, N(0, 0.01) last layer, zero biases and
  // momenta, dropout coins from `seed`: the same state as a new instance,
  // without reallocating (set_bf16_training() stays as it was).
  void reset(std::uint64_t seed);
  ~Mlp();
  Mlp(const Mlp&) = delete;
  Mlp& operator=(const Mlp&) = delete;

  int inputs() const { return layers_[0].in; }
  int classes() const { return layers_[2].out; }

  // Logits of n samples (rows of x, n x inputs) into out (n x classes).
  void logits(const float* x, int n, float* out) const;
  // Softmax probability of class `k` for each of n samples.
  std::vector<float> probability(const float* x, int n, int k) const;
  // Logit of class `k` minus the largest other logit: ranks samples where
  // probabilities have saturated to 1 in float (MDNet ranks by raw score).
  std::vector<float> margin(const float* x, int n, int k) const;

  // margin() of the rows rows[i], i < n, for ranking only
  // (hard negative mining): the two hidden layers run in bfloat16 when the
  // CPU has native bfloat16 dot products (about twice as fast), in float
  // otherwise. Guarantees: within ~2% of margin()'s spread of the margins.
  std::vector<float> ranking_margin(const float* const* rows, int n, int k) const;
  // Rows converted once into ranking_margin()'s input format (bfloat16
  // where bf16_ranking(), else float), one after another, for scoring many
  // windows of them without converting each time (hard negative mining).
  struct RankingRows {
    std::vector<std::uint16_t> bf16;
    std::vector<float> f32;
    int count = 0;
  };
  // out = rows[0 .. n-1] in that format; its buffers are reused.
  void prepare_ranking(const float* const* rows, int n, RankingRows& out) const;
  // ranking_margin() of prepared rows first .. first + n - 1, the same values
  // as of the unprepared rows. Requires 0 <= first, first + n <= rows.count,
  // rows prepared by an Mlp of the same inputs().
  std::vector<float> ranking_margin(const RankingRows& rows, int first, int n, int k) const;
  // Whether ranking_margin() runs in bfloat16 on this CPU.
  static bool bf16_ranking();

  // One SGD step on a mini-batch; returns the summed cross-entropy loss
  // before the step. Dropout masks come from the instance's seeded generator.
  float train_step(const float* x, const int* labels, int n, const SgdParams& params);
  // With `on` and bf16_ranking(), train_step() computes the first layer's
  // two products (its output and its weights' gradient: 64% of a step's
  // arithmetic at 1,368 inputs, 86% at 4,608) from bfloat16 inputs with
  // float sums, as mixed-precision training does; the weights, the rest of
  // the step and the update stay float. Off (the default): all float.
  void set_bf16_training(bool on) { bf16_training_ = on; }
  // Whether train_step() runs its first layer in bfloat16.
  bool bf16_training() const { return bf16_training_ && bf16_ranking(); }

  // Summed cross-entropy and the gradient of every parameter (no dropout),
  // in float: what train_step descends (without bf16_training()), for the
  // gradient check.
  float loss_and_gradient(const float* x, const int* labels, int n, std::vector<std::vector<float>>& grads) const;
  // Parameters in the order of the gradients: W4, b4, W5, b5, W6, b6.
  // Writes through them must come before the next ranking_margin() or
  // train_step(), or be followed by another call of parameters() (the
  // bfloat16 copy of the weights is refreshed only then).
  std::vector<std::vector<float>*> parameters();

 private:
  struct Layer {
    int in, out;
    std::vector<float> w, b, vw, vb;  // weights out x in, biases, momentum buffers
  };
  // y = x W^T + b (ReLU if `relu`) over n rows.
  void affine(int layer, const void* x, int n, bool relu, bool bf16_in, bool bf16_out, void* y) const;
  // Loss, and the gradients when `grads`; dropout with `dropout_rng`'s coins
  // when not null; the first layer in bfloat16 when `bf16`.
  float forward_backward(const float* x, const int* labels, int n, std::mt19937_64* dropout_rng,
                         std::vector<std::vector<float>>* grads, bool bf16 = false) const;
  // w16_[l] = layer l's weights in bfloat16 for l < layers, each unless
  // already so since the weights last changed.
  void convert_weights(int layers) const;
  void weights_changed() const { w16_current_[0] = w16_current_[1] = false; }
  Layer layers_[3];
  std::mt19937_64 rng_;
  // The weights and generator state that reset(seed) last drew: resetting
  // to the same seed again (each init() of a tracker) copies them instead
  // of drawing a million normal numbers (~30 ms of the first frame).
  struct Initial {
    std::uint64_t seed = 0;
    std::vector<float> w[3];
    std::mt19937_64 rng;
  } initial_;
  struct Kernels;  // oneDNN stream and cached primitives
  std::unique_ptr<Kernels> kernels_;
  // Scratch buffers kept between steps: fresh megabyte allocations cost page
  // faults that dwarf the arithmetic.
  mutable std::vector<float> h1_, h2_, z_, dz_, dh1_, dh2_;
  mutable std::vector<std::uint16_t> h16_, w16_[2], x16_, dh16_;
  mutable bool w16_current_[2] = {false, false};  // w16_[l] holds layer l's present weights
  bool bf16_training_ = false;
  mutable RankingRows ranking_scratch_;  // ranking_margin() of unprepared rows
  mutable std::vector<std::vector<float>> grads_;
};

}  // namespace ilnet::track
