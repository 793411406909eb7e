// Tracks a bright square across a synthetic frame sequence with ILNET, its
// model found where the package installed it, and scores the
// boxes with the OTB scorer: exit 0 when it kept the square.
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "ilnet/ilnet.hpp"

int main() {
  try {
    const cv::Size size(320, 240);
    auto frame_at = [&](int t) {
      cv::Mat f(size, CV_8UC3, cv::Scalar(40, 60, 80));
      cv::rectangle(f, cv::Rect(100 + 3 * t, 90 + t, 40, 40), cv::Scalar(230, 230, 230), cv::FILLED);
      return f;
    };
    std::printf("models: %s\n", ilnet::default_models_dir().c_str());
    // The typed factory with public parameters and a model loaded once (as
    // an application running several trackers would share it).
    ilnet::IlnetParams params;
    params.redetection = true;
    const auto model = ilnet::load_model(params.backbone);
    auto tracker = ilnet::create_ilnet(params, /*seed*/ 0, model);
    tracker->init(frame_at(0), ilnet::Box{100, 90, 40, 40});
    std::vector<ilnet::Box> boxes{{100, 90, 40, 40}}, truth{{100, 90, 40, 40}};
    for (int t = 1; t < 8; ++t) {
      boxes.push_back(tracker->update(frame_at(t)).box);
      truth.push_back({100.0 + 3 * t, 90.0 + t, 40, 40});
    }
    const double auc = ilnet::score_sequence(truth, boxes).curves.auc();
    std::printf("%s: AUC %.3f over %zu frames\n", tracker->name().c_str(), auc, boxes.size());
    return auc > 0.5 ? 0 : 1;
  } catch (const ilnet::Error& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 2;
  }
}
