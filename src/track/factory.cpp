// The tracker factory: names -> constructors.
#include <algorithm>
#include <functional>
#include <mutex>

#include "ilnet/error.hpp"
#include "ilnet/tracker.hpp"
#include "cnn_trackers.hpp"
#include "params.hpp"
#include "opencv_trackers.hpp"
#include "util/threads.hpp"

namespace ilnet {

namespace {

struct Entry {
  std::string name;
  TrackerMaker make;
  int randomised = -1;  // 1 / 0 when known without building one; -1: ask an instance
};

// The options' parameters meant for `tracker`: NAME, and TRACKER.NAME with
// the prefix taken off.
std::map<std::string, std::string> params_for(const std::string& tracker, const TrackerOptions& o) {
  std::map<std::string, std::string> out;
  for (const auto& [name, value] : o.params) {
    const auto dot = name.find('.');
    if (dot == std::string::npos) out[name] = value;
    else if (name.substr(0, dot) == tracker) out[name.substr(dot + 1)] = value;
  }
  return out;
}

template <typename P>
P params_of(const std::string& tracker, const TrackerOptions& o) {
  P p;
  if (!o.backbone.empty()) p.backbone = o.backbone;
  p.backbone_model = o.backbone_model;
  try {
    track::set_params(p, params_for(tracker, o));
  } catch (const Error& e) {
    throw Error("tracker " + tracker + ": " + e.what());
  }
  return p;
}

// Trackers without parameters refuse any meant for them.
void no_params(const std::string& tracker, const TrackerOptions& o) {
  const auto mine = params_for(tracker, o);
  if (!mine.empty()) throw Error("tracker " + tracker + ": unknown parameter '" + mine.begin()->first + "' (it has none)");
}

// Runs every call of the tracker it wraps, and its construction, with an
// OpenMP team size on the calling thread: TrackerOptions::threads, or with
// adaptive_threads up to that many.
class ThreadCountTracker : public Tracker {
 public:
  ThreadCountTracker(std::unique_ptr<Tracker> inner, int threads, bool adaptive)
      : inner_(std::move(inner)), threads_(threads), adaptive_(adaptive), team_(threads) {}
  void init(const cv::Mat& frame, const Box& box) override {
    OmpThreadScope scope(team());
    inner_->init(frame, box);
  }
  TrackResult update(const cv::Mat& frame) override {
    OmpThreadScope scope(team());
    return inner_->update(frame);
  }
  std::string name() const override { return inner_->name(); }
  bool provides_score() const override { return inner_->provides_score(); }
  bool randomised() const override { return inner_->randomised(); }
  std::string score_note() const override { return inner_->score_note(); }
  StageTimes stage_times() const override { return inner_->stage_times(); }

 private:
  int team() { return adaptive_ ? team_.next() : threads_; }
  std::unique_ptr<Tracker> inner_;
  int threads_;
  bool adaptive_;
  AdaptiveTeam team_;
};

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}

std::vector<Entry>& registry() {
  static std::vector<Entry> entries = {
      {"ilnet", [](const TrackerOptions& o) { return track::make_ilnet(params_of<track::IlnetParams>("ilnet", o), o.seed); }, 1},
      {"mdnet", [](const TrackerOptions& o) { return track::make_mdnet(params_of<track::MdnetParams>("mdnet", o), o.seed); }, 1},
      {"csrt", [](const TrackerOptions& o) { no_params("csrt", o); return make_opencv_tracker({OpenCvTrackerKind::kCsrt, {}, {}}); }, 0},
      {"kcf", [](const TrackerOptions& o) { no_params("kcf", o); return make_opencv_tracker({OpenCvTrackerKind::kKcf, {}, {}}); }, 0},
  };
  return entries;
}

}  // namespace

void register_tracker(const std::string& name, TrackerMaker make) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  for (auto& e : registry())
    if (e.name == name) {
      e.make = std::move(make);
      e.randomised = -1;
      return;
    }
  registry().push_back({name, std::move(make), -1});
}

std::vector<std::string> tracker_names() {
  std::lock_guard<std::mutex> lock(registry_mutex());
  std::vector<std::string> names;
  for (const auto& e : registry()) names.push_back(e.name);
  return names;
}

std::string default_tracker_name() { return "ilnet"; }

bool is_randomised(const std::string& name) {
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    for (const auto& e : registry())
      if (e.name == name && e.randomised >= 0) return e.randomised == 1;
  }
  return create_tracker(name)->randomised();
}

std::unique_ptr<Tracker> create_tracker(const std::string& name, const TrackerOptions& options) {
  TrackerMaker make;
  std::string available;
  {
    std::lock_guard<std::mutex> lock(registry_mutex());
    for (const auto& e : registry()) {
      if (name == e.name && !make) make = e.make;
      available += (available.empty() ? "" : ", ") + e.name;
    }
  }
  if (!make) throw Error("unknown tracker '" + name + "' (available: " + available + ")");
  if (options.threads < 0) throw Error("threads must be 0 (keep the current setting) or more, got " + std::to_string(options.threads));
  if (options.threads == 0) return make(options);
  std::unique_ptr<Tracker> inner;
  {
    OmpThreadScope scope(options.threads);  // CNN trackers build their primitives here
    inner = make(options);
  }
  return std::make_unique<ThreadCountTracker>(std::move(inner), options.threads, options.adaptive_threads);
}

std::vector<TrackerParam> tracker_params(const std::string& tracker) {
  std::vector<track::ParamInfo> info;
  if (tracker == "ilnet") info = track::describe_params(track::IlnetParams{});
  else if (tracker == "mdnet") info = track::describe_params(track::MdnetParams{});
  else if (const auto names = tracker_names(); std::find(names.begin(), names.end(), tracker) == names.end())
    throw Error("unknown tracker '" + tracker + "'");
  std::vector<TrackerParam> out;
  for (const auto& i : info) out.push_back({i.name, i.value, i.help});
  return out;
}

void check_tracker_params(const std::string& tracker, const TrackerOptions& options) {
  if (tracker == "ilnet") params_of<track::IlnetParams>(tracker, options);
  else if (tracker == "mdnet") params_of<track::MdnetParams>(tracker, options);
  else if (tracker == "csrt" || tracker == "kcf") no_params(tracker, options);
}

void check_init_box(const Box& box, int width, int height, const std::string& what) {
  if (!box.valid())
    throw Error(what + ": box " + format_box(box) + " must have finite coordinates and positive width and height");
  if (area_inside(box, width, height) <= 0)
    throw Error(what + ": box " + format_box(box) + " lies outside the " + std::to_string(width) + "x" +
                std::to_string(height) + " frame");
  // A target larger than the whole frame is a mistake (and the CNN trackers'
  // context crops grow with it: 8000 px asked for gigabytes).
  if (box.w > width || box.h > height)
    throw Error(what + ": box " + format_box(box) + " is larger than the " + std::to_string(width) + "x" +
                std::to_string(height) + " frame");
}

}  // namespace ilnet
