#pragma once
// VGG-M conv1-3 with MDNet's geometry built in OpenCV's DNN module: an
// independent implementation for the VGG-M test and the speed baseline of the
// benchmark. Input NCHW, RGB - 128; output conv3 after ReLU.
#include <opencv2/dnn.hpp>

#include "nn/models.hpp"

namespace ilnet {

inline cv::dnn::Net opencv_vggm(const nn::VggmWeights& w) {
  cv::dnn::Net net;
  auto conv = [&](const char* name, const nn::ConvParams& p, int k, int stride, int cin, int cout) {
    cv::dnn::LayerParams lp;
    lp.name = name, lp.type = "Convolution";
    lp.set("kernel_size", k), lp.set("stride", stride), lp.set("num_output", cout), lp.set("bias_term", true);
    const int wshape[] = {cout, cin, k, k};
    lp.blobs.push_back(cv::Mat(4, wshape, CV_32F, const_cast<float*>(p.weights.data())).clone());
    lp.blobs.push_back(cv::Mat(1, cout, CV_32F, const_cast<float*>(p.bias.data())).clone());
    net.addLayerToPrev(name, "Convolution", lp);
    cv::dnn::LayerParams relu;
    net.addLayerToPrev(std::string(name) + "_relu", "ReLU", relu);
  };
  auto lrn_pool = [&](const char* name) {
    cv::dnn::LayerParams lrn;
    lrn.set("local_size", 5), lrn.set("alpha", 1e-4), lrn.set("beta", 0.75), lrn.set("bias", 2.0);
    lrn.set("norm_by_size", false);
    net.addLayerToPrev(std::string(name) + "_lrn", "LRN", lrn);
    cv::dnn::LayerParams pool;
    pool.set("pool", "max"), pool.set("kernel_size", 3), pool.set("stride", 2);
    net.addLayerToPrev(std::string(name) + "_pool", "Pooling", pool);
  };
  conv("conv1", w.conv1, 7, 2, 3, 96);
  lrn_pool("l1");
  conv("conv2", w.conv2, 5, 2, 96, 256);
  lrn_pool("l2");
  conv("conv3", w.conv3, 3, 1, 256, 512);
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}


}  // namespace ilnet
