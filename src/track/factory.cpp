// The tracker factories: typed ones for the CNN trackers, and names ->
// constructors.
#include <functional>
#include <mutex>
#include <optional>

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
  TrackerInfo info;
  // The built-in trackers' parameters, and their check without building one;
  // empty for registered trackers (their makers see TrackerOptions::params).
  std::function<std::vector<TrackerParam>()> params;
  std::function<void(const TrackerOptions&)> check_params;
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
  if (o.model && !o.backbone.empty() && o.backbone != o.model->info().name)
    throw Error("tracker " + tracker + ": backbone '" + o.backbone + "' asked for, but the model given is '" +
                o.model->info().name + "'");
  if (!o.backbone.empty()) p.backbone = o.backbone;
  p.backbone_model = o.backbone_model;
  p.models_dir = o.models_dir;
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

// A CNN tracker's registry entry: built from P with the options' parameters.
template <typename P>
Entry cnn_entry(const std::string& name, std::unique_ptr<Tracker> (*make)(const P&, std::uint64_t, std::shared_ptr<const Model>),
                const std::string& baseline) {
  return {name, [name, make](const TrackerOptions& o) { return make(params_of<P>(name, o), o.seed, o.model); },
          {true, "", P{}.backbone, baseline},
          [] {
            std::vector<TrackerParam> out;
            for (const auto& i : track::describe_params(P{})) out.push_back({i.name, i.value, i.help});
            return out;
          },
          [name](const TrackerOptions& o) { params_of<P>(name, o); }};
}

Entry opencv_entry(const std::string& name, OpenCvTrackerKind kind) {
  return {name,
          [name, kind](const TrackerOptions& o) {
            no_params(name, o);
            return make_opencv_tracker({kind, {}, {}});
          },
          {false, opencv_score_note(kind), "", ""}, [] { return std::vector<TrackerParam>(); },
          [name](const TrackerOptions& o) { no_params(name, o); }};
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
  const TrackerDiagnostics* diagnostics() const override { return inner_->diagnostics() ? &diagnostics_ : nullptr; }
  ThreadCountTracker(const ThreadCountTracker&) = delete;
  ThreadCountTracker& operator=(const ThreadCountTracker&) = delete;

 private:
  // The inner tracker's diagnostics; its size profile, which forwards the
  // network, runs with the tracker's thread count (the most, when adaptive).
  class Diagnostics : public TrackerDiagnostics {
   public:
    explicit Diagnostics(const ThreadCountTracker& t) : t_(t) {}
    StageTimes stage_times() const override { return inner().stage_times(); }
    std::vector<ScoreMap> score_maps() const override { return inner().score_maps(); }
    std::vector<SizeScore> size_profile(const cv::Mat& frame, const Box& at) const override {
      OmpThreadScope scope(t_.threads_);
      return inner().size_profile(frame, at);
    }
    bool has_size_profile() const override { return inner().has_size_profile(); }

   private:
    const TrackerDiagnostics& inner() const { return *t_.inner_->diagnostics(); }
    const ThreadCountTracker& t_;
  };

  int team() { return adaptive_ ? team_.next() : threads_; }
  std::unique_ptr<Tracker> inner_;
  int threads_;
  bool adaptive_;
  AdaptiveTeam team_;
  Diagnostics diagnostics_{*this};
};

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}

// Builds a tracker with `threads` OpenMP threads (0: the caller's setting).
std::unique_ptr<Tracker> with_threads(const std::function<std::unique_ptr<Tracker>()>& make, int threads,
                                      bool adaptive) {
  if (threads < 0) throw Error("threads must be 0 (keep the current setting) or more, got " + std::to_string(threads));
  if (threads == 0) return make();
  std::unique_ptr<Tracker> inner;
  {
    OmpThreadScope scope(threads);  // CNN trackers build their primitives here
    inner = make();
  }
  return std::make_unique<ThreadCountTracker>(std::move(inner), threads, adaptive);
}

std::vector<Entry>& registry() {
  static std::vector<Entry> entries = {
      cnn_entry<IlnetParams>("ilnet", track::make_ilnet, "mdnet"),  // the paper's comparison
      cnn_entry<MdnetParams>("mdnet", track::make_mdnet, ""),
      opencv_entry("csrt", OpenCvTrackerKind::kCsrt),
      opencv_entry("kcf", OpenCvTrackerKind::kKcf),
  };
  return entries;
}

// A CNN tracker from its typed parameters, their ranges checked first.
template <typename P>
std::unique_ptr<Tracker> create_checked(const char* factory, const P& params, std::uint64_t seed,
                                        std::shared_ptr<const Model> model, int threads, bool adaptive,
                                        std::unique_ptr<Tracker> (*make)(const P&, std::uint64_t,
                                                                         std::shared_ptr<const Model>)) {
  try {
    track::check_params(params);
  } catch (const Error& e) {
    throw Error(std::string(factory) + ": " + e.what());
  }
  return with_threads([&] { return make(params, seed, model); }, threads, adaptive);
}

}  // namespace

std::unique_ptr<Tracker> create_ilnet(const IlnetParams& params, std::uint64_t seed, std::shared_ptr<const Model> model,
                                      int threads, bool adaptive_threads) {
  return create_checked("create_ilnet", params, seed, std::move(model), threads, adaptive_threads, track::make_ilnet);
}

std::unique_ptr<Tracker> create_mdnet(const MdnetParams& params, std::uint64_t seed, std::shared_ptr<const Model> model,
                                      int threads, bool adaptive_threads) {
  return create_checked("create_mdnet", params, seed, std::move(model), threads, adaptive_threads, track::make_mdnet);
}

void register_tracker(const std::string& name, TrackerMaker make, TrackerInfo info) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  for (auto& e : registry())
    if (e.name == name) {
      e = {name, std::move(make), std::move(info), {}, {}};
      return;
    }
  registry().push_back({name, std::move(make), std::move(info), {}, {}});
}

std::vector<std::string> tracker_names() {
  std::lock_guard<std::mutex> lock(registry_mutex());
  std::vector<std::string> names;
  for (const auto& e : registry()) names.push_back(e.name);
  return names;
}

std::string default_tracker_name() { return "ilnet"; }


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
  return with_threads([&] { return make(options); }, options.threads, options.adaptive_threads);
}

namespace {

// A copy of the named entry, if there is one.
std::optional<Entry> entry_of(const std::string& name) {
  std::lock_guard<std::mutex> lock(registry_mutex());
  for (const auto& e : registry())
    if (e.name == name) return e;
  return std::nullopt;
}

}  // namespace

TrackerInfo tracker_info(const std::string& name) {
  const auto e = entry_of(name);
  if (!e) throw Error("unknown tracker '" + name + "'");
  return e->info;
}

bool is_randomised(const std::string& name) { return tracker_info(name).randomised; }

std::vector<TrackerParam> tracker_params(const std::string& tracker) {
  const auto e = entry_of(tracker);
  if (!e) throw Error("unknown tracker '" + tracker + "'");
  return e->params ? e->params() : std::vector<TrackerParam>();
}

void check_tracker_params(const std::string& tracker, const TrackerOptions& options) {
  const auto e = entry_of(tracker);
  if (e && e->check_params) e->check_params(options);  // an unknown name is create_tracker()'s to report
}

void check_init_box(const Box& box, int width, int height, const std::string& what, BoxShown shown) {
  const std::string text = shown == BoxShown::kAsInFile ? format_file_box(box) : format_box(box);
  const std::string counting = shown == BoxShown::kAsInFile ? " (box files count pixels from 1)" : " (0-based)";
  if (!box.valid())
    throw Error(what + ": box " + text + " must have finite coordinates and positive width and height");
  if (area_inside(box, width, height) <= 0)
    throw Error(what + ": box " + text + " lies outside the " + std::to_string(width) + "x" +
                std::to_string(height) + " frame" + counting);
  // A target larger than the whole frame is a mistake (and the CNN trackers'
  // context crops grow with it: 8000 px asked for gigabytes).
  if (box.w > width || box.h > height)
    throw Error(what + ": box " + text + " is larger than the " + std::to_string(width) + "x" +
                std::to_string(height) + " frame");
}

}  // namespace ilnet
