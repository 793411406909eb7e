#include "channel_means.hpp"

#include <algorithm>

namespace ilnet::nn {

namespace {
// Channels one task sums: one cache line of each cell's row, so that a
// team of 2 shares even a few dozen channels evenly.
constexpr int kChannelBlock = 16;
// Below this many floats the team's start costs more than the sums.
constexpr std::size_t kParallelFloats = std::size_t(1) << 16;
}  // namespace

void channel_means_nhwc(const float* src, float* dst, int images, int cells, int channels) {
  const int blocks = (channels + kChannelBlock - 1) / kChannelBlock;
  const long tasks = long(images) * blocks;
  const bool parallel = std::size_t(images) * cells * channels >= kParallelFloats && tasks > 1;
#pragma omp parallel for schedule(static) if (parallel)
  for (long t = 0; t < tasks; ++t) {
    const int image = int(t / blocks), first = int(t % blocks) * kChannelBlock;
    const int width = std::min(kChannelBlock, channels - first);
    double sums[kChannelBlock] = {};
    const float* row = src + std::size_t(image) * cells * channels + first;
    for (int k = 0; k < cells; ++k, row += channels)
#pragma omp simd
      for (int c = 0; c < width; ++c) sums[c] += double(row[c]);
    float* out = dst + std::size_t(image) * channels + first;
    for (int c = 0; c < width; ++c) out[c] = float(sums[c] / cells);
  }
}

}  // namespace ilnet::nn
