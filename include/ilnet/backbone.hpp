#pragma once
// Frozen CNN trunks: images in, channels-last feature maps out, with the exact
// geometry that maps feature cells back to input pixels.
//
// As in ncnn's Net / Extractor: a Model (graph, weights, taps) is immutable
// and shared by any number of trackers and threads; each Backbone made from
// it keeps its own per-call state (oneDNN primitives per input shape,
// buffers), so one Backbone serves one thread at a time.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ilnet {

// One image's feature map, channels-last: the C-vector of cell (row, col)
// starts at data[(row * width + col) * channels].
struct FeatureMap {
  int height = 0, width = 0, channels = 0;
  std::vector<float> data;
  const float* cell(int row, int col) const { return data.data() + (std::size_t(row) * width + col) * channels; }
};

struct BackboneInfo {
  std::string name;          // factory name, e.g. "vggm"
  std::string description;   // what it is
  std::string source;        // the file it was read from
  int stride = 16;           // input pixels per feature cell at the output tap(s)
  int channels = 0;          // channels at the output tap (all taps' together)
  bool valid_padding = false;  // true: no padding anywhere (VGG-M), cells are exact
  int receptive_field = 0;   // of one output cell, input pixels (before clipping; the largest of the taps')
};

class Backbone {
 public:
  virtual ~Backbone() = default;
  virtual const BackboneInfo& info() const = 0;

  // Requires: images non-empty, all 8-bit BGR of one size, at least the
  // smallest size the network takes. Guarantees: one feature map per image
  // from the output tap(s), stride 16; several taps' channels concatenated
  // per cell, in tap order. Throws ilnet::Error otherwise. Not thread-safe:
  // one thread at a time per Backbone.
  virtual std::vector<FeatureMap> forward(const std::vector<cv::Mat>& images) = 0;

  // Feature-map size for an input of `input` pixels.
  virtual cv::Size output_size(cv::Size input) const = 0;

  // Input-pixel position (x, y) of the centre of cell (row, col)'s receptive
  // field, in 0-based pixel coordinates (the centre of pixel k is k). Exact:
  // it follows every stride and (input-size dependent) pad on the way.
  virtual cv::Point2d cell_center(int row, int col, cv::Size input) const = 0;
};

// An immutable network; thread-safe. Every Backbone made from it shares its
// graph and weights (and the weights oneDNN reordered for a primitive, made
// once for all of them) and keeps it alive.
class Model {
 public:
  virtual ~Model() = default;
  virtual const BackboneInfo& info() const = 0;
  // Guarantees: a new Backbone over this model with its own per-call state.
  virtual std::unique_ptr<Backbone> new_backbone() const = 0;
};

struct BackboneListing {
  std::string name, description, source;
  bool available = false;  // its model file is present
  std::string problem;     // why it is not available
};

// The folder the backbones' model files are read from when none is given:
// <prefix>/share/ilnet/models beside an installed libilnet, else the source
// tree's models/ (filled by scripts/fetch_models.sh) for a build-tree one.
std::filesystem::path default_models_dir();

// The backbones the factory knows, whether each one's model file is present
// in `models_dir` (empty: default_models_dir()).
std::vector<BackboneListing> list_backbones(const std::filesystem::path& models_dir = {});

// Reads a backbone's model by name from its model file: `model_path`, or the
// backbone's file in `models_dir` (empty: default_models_dir()); "vggm" needs
// MatConvNet's imagenet-vgg-m.mat. Throws ilnet::Error naming the file when it
// is missing or corrupt, or listing the names for an unknown one.
std::shared_ptr<const Model> load_model(const std::string& name, const std::string& model_path = "",
                                        const std::filesystem::path& models_dir = {});

// load_model(...)->new_backbone(): a backbone with a model of its own.
std::unique_ptr<Backbone> load_backbone(const std::string& name, const std::string& model_path = "",
                                        const std::filesystem::path& models_dir = {});

}  // namespace ilnet
