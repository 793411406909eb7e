#pragma once
// The global average pool of an NHWC tensor: each image's mean over its
// cells, channel by channel. The engine's kGlobalAvgPool (the squeeze of
// MobileNetV3's squeeze-and-excite blocks): for a mean over H and W of NHWC
// data oneDNN 2.6 has only its reference implementation of reduction_mean,
// 0.5-2.3 ms a call on 2 cores for the trunk's maps, which was most of a
// 299 px forward; this reads the map once, in a few tens of microseconds.
// Exposed for its test.
#include <cstddef>

namespace ilnet::nn {

// dst[i * channels + c] = the mean over cells k < cells of
// src[(i * cells + k) * channels + c], for i < images and c < channels,
// summed in double in cell order, divided in double and then rounded to
// float: the same bits as nn/reference.cpp's global_avg_pool, for any
// OpenMP team (the team splits images and channels, never one channel's
// sum). Requires images, cells, channels >= 1 and dst not overlapping src.
void channel_means_nhwc(const float* src, float* dst, int images, int cells, int channels);

}  // namespace ilnet::nn
