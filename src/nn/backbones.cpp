// The backbone factory: names -> model files -> GraphModel.
#include <dlfcn.h>

#include <functional>

#include "ilnet/error.hpp"
#include "models.hpp"

#ifndef ILNET_DEFAULT_MODELS_DIR
#define ILNET_DEFAULT_MODELS_DIR "models"
#endif
#ifndef ILNET_DEFAULT_SHARED_DIR
#define ILNET_DEFAULT_SHARED_DIR "../shared"
#endif

namespace ilnet {

namespace {

namespace fs = std::filesystem;

// The coral TFLite model is not fetched by scripts/fetch_models.sh: it is read
// from the models folder when there, else from the source tree's ../shared.
fs::path coral_model(const fs::path& models) {
  const fs::path rel = fs::path("coral-mobilenet-v1") / "mobilenet_v1_1.0_224_quant_embedding_extractor.tflite";
  std::error_code ec;
  if (fs::exists(models / rel, ec)) return models / rel;
  return fs::path(ILNET_DEFAULT_SHARED_DIR) / "models" / rel;
}

struct Spec {
  const char* name;
  const char* description;
  std::function<fs::path(const fs::path& models)> default_path;
  std::function<std::shared_ptr<const Model>(const fs::path&)> load;
};

std::shared_ptr<const Model> tfjs_model(const fs::path& file, const char* name, const char* description,
                                        const std::vector<std::string>& taps, nn::InputFormat format) {
  nn::ImportedGraph g = nn::import_tfjs(file, taps);
  BackboneInfo info;
  info.name = name;
  info.description = description;
  info.source = file.string();
  info.stride = 16;
  return nn::GraphModel::create(info, std::move(g.graph), g.outputs, format);
}

const std::vector<Spec>& specs() {
  static const std::vector<Spec> all = {
      // Two taps of the stride-16 stage: expanded_conv_11 (the stage's end, 88
      // ch) and expanded_conv_9 (64 ch, two blocks shallower, a smaller
      // receptive field: less of the surroundings in a small target's cells).
      {"mobilenetv3",
       "MobileNetV3-Large x0.75, COCO CenterNet trunk (@vladmandic/human 3.3.6), taps expanded_conv_9 + 11, input RGB "
       "0..255",
       [](const fs::path& m) { return m / "mobilenet_v3_centernet" / "model.json"; },
       [](const fs::path& f) {
         return tfjs_model(f, "mobilenetv3",
                           "MobileNetV3-Large x0.75, COCO CenterNet trunk (@vladmandic/human 3.3.6), "
                           "taps expanded_conv_9 + 11",
                           {"tower_0/MobilenetV3/expanded_conv_9/add", "tower_0/MobilenetV3/expanded_conv_11/add"},
                           {true, 0.f, 1.f});
       }},
      {"mobilenetv2", "MobileNetV2-1.4, ImageNet then fine-tuned (nsfwjs 4.4.0 mobilenet_v2_mid), input RGB/255",
       [](const fs::path& m) { return m / "mobilenet_v2_nsfwjs" / "model.json"; },
       [](const fs::path& f) {
         return tfjs_model(f, "mobilenetv2", "MobileNetV2-1.4 (nsfwjs 4.4.0 mobilenet_v2_mid)",
                           {"MobilenetV2/expanded_conv_12/add"}, {true, 0.f, 1.f / 255.f});
       }},
      {"mobilenetv1", "MobileNetV1-1.0 ImageNet, uint8 TFLite (Coral test data, ../shared), input RGB (p-128)/128",
       coral_model,
       [](const fs::path& f) {
         nn::ImportedGraph g = nn::import_tflite(f, {"Conv2d_11_pointwise"});
         BackboneInfo info;
         info.name = "mobilenetv1";
         info.description = "MobileNetV1-1.0 ImageNet (Coral uint8 TFLite, dequantised)";
         info.source = f.string();
         return nn::GraphModel::create(info, std::move(g.graph), g.outputs[0],
                                                 nn::InputFormat{true, 128.f, 1.f / 128.f});
       }},
      {"vggm", "VGG-M conv1-3 from MatConvNet's imagenet-vgg-m.mat (MDNet's network), input RGB - 128",
       [](const fs::path& m) { return m / "imagenet-vgg-m.mat"; },
       [](const fs::path& f) { return nn::make_vggm(nn::read_matconvnet_vggm(f), f.string()); }},
  };
  return all;
}

fs::path or_default(const fs::path& models) { return models.empty() ? default_models_dir() : models; }

}  // namespace

fs::path default_models_dir() {
  // Installed: <prefix>/lib/libilnet.so beside <prefix>/share/ilnet/models.
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&default_models_dir), &info) && info.dli_fname) {
    // The loader's name may be "$ORIGIN/../../../libilnet.so" expanded (the
    // Python module's RUNPATH): resolve the dots before going up.
    std::error_code ec;
    const fs::path library = fs::weakly_canonical(fs::path(info.dli_fname), ec);
    const fs::path installed = library.parent_path().parent_path() / "share" / "ilnet" / "models";
    if (fs::is_directory(installed, ec)) return installed;
  }
  return ILNET_DEFAULT_MODELS_DIR;
}

std::vector<BackboneListing> list_backbones(const fs::path& models_dir) {
  const fs::path models = or_default(models_dir);
  std::vector<BackboneListing> out;
  for (const auto& s : specs()) {
    const fs::path file = s.default_path(models);
    BackboneListing l{s.name, s.description, file.string(), false, ""};
    std::error_code ec;
    l.available = fs::exists(file, ec);
    if (!l.available) l.problem = "model file not found";
    out.push_back(l);
  }
  return out;
}

std::shared_ptr<const Model> load_model(const std::string& name, const std::string& model_path,
                                        const fs::path& models_dir) {
  std::string available;
  for (const auto& s : specs()) {
    if (name != s.name) {
      available += (available.empty() ? "" : ", ") + std::string(s.name);
      continue;
    }
    const fs::path file = model_path.empty() ? s.default_path(or_default(models_dir)) : fs::path(model_path);
    std::error_code ec;
    if (fs::is_directory(file, ec)) fail(file, "is a folder; the backbone needs its model file (model.json, .tflite or .mat)");
    return s.load(file);
  }
  throw Error("unknown backbone '" + name + "' (available: " + available + ")");
}

std::unique_ptr<Backbone> load_backbone(const std::string& name, const std::string& model_path,
                                        const fs::path& models_dir) {
  return load_model(name, model_path, models_dir)->new_backbone();
}

}  // namespace ilnet
