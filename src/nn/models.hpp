#pragma once
// The networks the project ships builders and importers for (internal).
#include <filesystem>
#include <memory>

#include "graph_backbone.hpp"

namespace ilnet::nn {

// conv1-3 of VGG-M with MDNet's geometry: conv1 7x7/2 96, ReLU, LRN, max 3x3/2;
// conv2 5x5/2 256, ReLU, LRN, max 3x3/2; conv3 3x3/1 512, ReLU; no padding.
// 107 -> 3x3, 139 -> 5x5, 299 -> 15x15; receptive field 75, stride 16.
struct VggmWeights {
  ConvParams conv1, conv2, conv3;  // weights and biases only; geometry is set by make_vggm
};
std::shared_ptr<GraphModel> make_vggm(VggmWeights weights, const std::string& source);

// MatConvNet simplenn model (imagenet-vgg-m.mat): layers{i} with weights = {W
// (h x w x cin x cout), b}. Takes the first three conv layers. Throws
// ilnet::Error naming the file when it is missing, unreadable or not VGG-M.
VggmWeights read_matconvnet_vggm(const std::filesystem::path& file);

}  // namespace ilnet::nn

namespace ilnet::nn {

// A tfjs graph model folder (model.json + the weight shards its manifest
// names): the part of the graph that computes `outputs` (node names, matched
// by suffix), translated into our layers. Weights may be float32, uint8/uint16
// affine-quantised (w = q * scale + min) or float16. Hard-swish and
// hard-sigmoid written out as Add/Relu6/Mul are recognised as such, and
// activations are folded into the convolution before them. Throws ilnet::Error
// naming the file on a missing or corrupt file or an unsupported op.
struct ImportedGraph {
  Graph graph;
  std::vector<int> outputs;  // node ids, in the order asked
};
ImportedGraph import_tfjs(const std::filesystem::path& model_json, const std::vector<std::string>& outputs);

}  // namespace ilnet::nn

namespace ilnet::nn {

// A TFLite model (uint8 / int8 affine-quantised or float32 weights) as a float
// graph; `outputs` are matched as substrings of tensor names. Throws
// ilnet::Error naming the file on a missing or corrupt file or an
// unsupported operator.
ImportedGraph import_tflite(const std::filesystem::path& file, const std::vector<std::string>& outputs);

}  // namespace ilnet::nn
