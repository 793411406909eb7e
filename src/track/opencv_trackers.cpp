#include "opencv_trackers.hpp"

#include <opencv2/tracking.hpp>

#include "ilnet/error.hpp"

namespace ilnet {

namespace {

class OpenCvTracker : public Tracker {
 public:
  explicit OpenCvTracker(const OpenCvTrackerParams& params) : params_(params) {}

  void init(const cv::Mat& frame, const Box& box) override {
    check_init_box(box, frame.cols, frame.rows, "initial box");
    impl_ = create();
    last_ = box;
    impl_->init(frame, to_rect(box));
  }

  TrackResult update(const cv::Mat& frame) override {
    if (!impl_) throw Error(name() + ": update() called before init()");
    cv::Rect rect;
    const bool located = impl_->update(frame, rect);
    const Box box{double(rect.x), double(rect.y), double(rect.width), double(rect.height)};
    TrackResult result;
    result.located = located && box.valid();
    if (result.located) last_ = box;
    result.box = last_;
    return result;
  }

  std::string name() const override { return params_.kind == OpenCvTrackerKind::kCsrt ? "csrt" : "kcf"; }
  bool provides_score() const override { return false; }

 private:
  cv::Ptr<cv::Tracker> create() const {
    if (params_.kind == OpenCvTrackerKind::kCsrt) return cv::TrackerCSRT::create(params_.csrt);
    return cv::TrackerKCF::create(params_.kcf);
  }
  static cv::Rect to_rect(const Box& b) {
    return cv::Rect(int(std::lround(b.x)), int(std::lround(b.y)), std::max(1, int(std::lround(b.w))),
                    std::max(1, int(std::lround(b.h))));
  }

  OpenCvTrackerParams params_;
  cv::Ptr<cv::Tracker> impl_;
  Box last_;
};

}  // namespace

std::unique_ptr<Tracker> make_opencv_tracker(const OpenCvTrackerParams& params) {
  return std::make_unique<OpenCvTracker>(params);
}

std::string opencv_score_note(OpenCvTrackerKind kind) {
  return std::string("OpenCV's Tracker") + (kind == OpenCvTrackerKind::kCsrt ? "CSRT" : "KCF") +
         " gives no confidence score, only whether it located the target";
}

}  // namespace ilnet
