#pragma once
// The global average pool of an NHWC tensor: each image's mean over its
// cells, channel by channel. The engine's kGlobalAvgPool (the squeeze of
// MobileNetV3's squeeze-and-excite blocks): oneDNN 2.6 has only its
// reference implementation of reduction_mean for NHWC, 1-2 ms for a
// 96x38x38 map on 2 cores, which was most of a 299 px forward; this reads
// the map once, a few tens of microseconds. Exposed for its test.
#include <cstddef>

namespace ilnet::nn {

// dst[i * channels + c] = the mean over cells k < cells of
// src[(i * cells + k) * channels + c], for i < images and c < channels,
// summed in double in cell order and rounded once to float: the same bits
// as nn/reference.cpp's global_avg_pool, for any OpenMP team (the team
// splits images and channels, never one channel's sum). Requires
// images, cells, channels >= 1 and dst not overlapping src.
void channel_means_nhwc(const float* src, float* dst, int images, int cells, int channels);

}  // namespace ilnet::nn
