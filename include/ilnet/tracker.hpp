#pragma once
// The single-object tracker interface, the typed factories of the CNN
// trackers and the factory that builds trackers by name (in the manner of
// OpenCV's tracking module).
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "ilnet/backbone.hpp"
#include "ilnet/box.hpp"
#include "ilnet/tracker_params.hpp"

namespace ilnet {

// What update() reports for one frame.
struct TrackResult {
  Box box;                       // 0-based image coordinates
  std::optional<double> score;   // confidence in [0, 1]; empty when the tracker has none
  bool located = true;           // false: the tracker lost the target and kept its last box
};

// A tracker's candidate scores in the last frame, for looking into what it
// saw: a grid of object probabilities laid over an image area.
struct ScoreMap {
  std::string name;     // which step scored them (ILNET: "coarse", "fine")
  cv::Mat probability;  // CV_32F rows x cols in [0, 1]; NaN where no candidate was scored
  Box area;             // 0-based image area the grid covers, cell (0, 0) at its top left
};

// The object head's verdict on one size of a box (TrackerDiagnostics::size_profile).
struct SizeScore {
  double factor = 1;  // the scored box's size over the size of the box given
  double margin = 0;  // the object head's logit margin there (probability 1 / (1 + e^-margin))
};

// The sizes a size profile scores: 1.05^k times the box given, k = -6..6
// (0.746 .. 1.340), smallest first.
std::vector<double> size_profile_factors();

// Accumulated per-stage wall time of one tracker instance, seconds, keyed by
// stage name (the constants of `stage`). A name that starts with
// "first_frame" is timed once a sequence (init() or a part of it), any other
// over the frames after the first (stage::per_sequence()).
using StageTimes = std::map<std::string, double>;

// The stages the CNN trackers time: the rows of the paper's Table I, and
// the parts of the first frame.
namespace stage {
inline constexpr const char* kCandidates = "candidate_processing";
inline constexpr const char* kTrainingData = "training_data_processing";
inline constexpr const char* kUpdate = "network_update";
inline constexpr const char* kFirstFrame = "first_frame_training";  // all of init()
inline constexpr const char* kFrames = "frame_processing";          // all of each update()
// The part of kFrames the scale filter takes (absent without one).
inline constexpr const char* kScaleFilter = "scale_filter";
// Parts of init(), which add up to it: the training samples' features (maps
// or patches forwarded, features interpolated; the state reset before them
// and the samples kept after), each head's SGD (the object head's with its
// hard negative mining), and the box regressor (its samples' features and
// its fit; absent when the tracker has none).
inline constexpr const char* kFirstFrameTrainingData = "first_frame_training_data";
inline constexpr const char* kFirstFrameObjectHead = "first_frame_object_head";
inline constexpr const char* kFirstFrameLocalisationHead = "first_frame_localisation_head";
inline constexpr const char* kFirstFrameBoxRegression = "first_frame_box_regression";
// Whether a stage is timed once a sequence (its name starts with
// "first_frame"), not over the frames after the first.
inline bool per_sequence(std::string_view name) { return name.substr(0, 11) == "first_frame"; }
}  // namespace stage

// What a tracker can show of its work beyond its boxes, for the evaluator's
// timing table and the CLI's score-map images (Tracker::diagnostics()).
class TrackerDiagnostics {
 public:
  virtual ~TrackerDiagnostics() = default;
  // Per-stage wall time since the last init().
  virtual StageTimes stage_times() const = 0;
  // The candidate score maps of the last init() / update(); empty for
  // trackers that have none.
  virtual std::vector<ScoreMap> score_maps() const { return {}; }
  // How the object head ranks sizes about one place: its margins for the
  // boxes of `at`'s centre and size_profile_factors() times its size in
  // `frame` (for instance at the ground truth, to see which size the head
  // draws the tracker's estimate toward), with the head as it is now (after
  // the last update()'s training). ILNET reads the features from 139 px
  // maps at five scales 15% apart forwarded around `at` (its fine step
  // reads sizes within 1.05 from the search map and two maps at 1.05^+-1,
  // so near the true size the two may differ a little), MDNet_N from
  // forwarded patches, as it scores its candidates. Requires init() before and a valid `at`;
  // guarantees the tracker's state and random stream are as they were (its
  // boxes do not change), but uses its network, so not concurrently with
  // its other calls. Empty for trackers without an object head, before
  // init(), or where `at` is not a valid box.
  virtual std::vector<SizeScore> size_profile(const cv::Mat& frame, const Box& at) const {
    (void)frame, (void)at;
    return {};
  }
  // Whether size_profile() profiles at all (the trackers with an object
  // head: ilnet, mdnet); false: it is always empty.
  virtual bool has_size_profile() const { return false; }
};

class Tracker {
 public:
  virtual ~Tracker() = default;

  // Requires: frame is a non-empty 8-bit BGR image; box.valid() and the box
  // overlaps the frame. Guarantees: the tracker forgets any earlier target and
  // the next update() follows this one. Calling init() again re-initialises the
  // same instance. Throws ilnet::Error on a box that breaks the requirement.
  virtual void init(const cv::Mat& frame, const Box& box) = 0;

  // Requires: init() was called; frame has the size of the init frame.
  // Guarantees: a valid box; when located is false the box is the last located
  // one (the tracker never jumps to a box it does not believe in).
  virtual TrackResult update(const cv::Mat& frame) = 0;

  virtual std::string name() const = 0;
  // True when update() fills TrackResult::score.
  virtual bool provides_score() const = 0;
  // Stage times and score maps; null for trackers that keep none. Valid
  // while the tracker lives.
  virtual const TrackerDiagnostics* diagnostics() const { return nullptr; }
};

// ILNET (paper Sections III-IV) and MDNet_N. Throws ilnet::Error naming the
// first parameter outside its range (the ranges `ilnet trackers --params`
// lists). `model`: the
// network the tracker runs, shared with any others and never changed
// (load_model()); when given it is what runs, whatever params.backbone says;
// null: the one params.backbone / backbone_model / models_dir name, loaded
// for this tracker. With threads > 0 the tracker is built and runs with that
// many OpenMP threads (see TrackerOptions). Throws ilnet::Error when the
// model file cannot be read.
std::unique_ptr<Tracker> create_ilnet(const IlnetParams& params = {}, std::uint64_t seed = 0,
                                      std::shared_ptr<const Model> model = nullptr, int threads = 0,
                                      bool adaptive_threads = false);
std::unique_ptr<Tracker> create_mdnet(const MdnetParams& params = {}, std::uint64_t seed = 0,
                                      std::shared_ptr<const Model> model = nullptr, int threads = 0,
                                      bool adaptive_threads = false);

// Options every tracker of the factory understands.
struct TrackerOptions {
  TrackerOptions(std::uint64_t seed_ = 0, std::string backbone_ = {}, std::string backbone_model_ = {},
                 int threads_ = 0, bool adaptive_threads_ = false)
      : seed(seed_),
        backbone(std::move(backbone_)),
        backbone_model(std::move(backbone_model_)),
        threads(threads_),
        adaptive_threads(adaptive_threads_) {}
  std::uint64_t seed = 0;      // fixes every random choice of a randomised tracker
  std::string backbone;        // CNN trackers: backbone name (empty: their default)
  std::string backbone_model;  // CNN trackers: model file (empty: the backbone's default)
  std::string models_dir;      // CNN trackers: folder of the backbones' model files (empty: default_models_dir())
  // CNN trackers: the network to run, shared (load_model()); null: loaded
  // from backbone / backbone_model / models_dir. With a backbone name too,
  // the two must agree.
  std::shared_ptr<const Model> model;
  // OpenMP threads (oneDNN and the CNN heads) the tracker is built and run
  // with, on the thread that calls it; 0: that thread's current setting.
  // OpenCV's own threads (cv::setNumThreads) are the application's to set.
  int threads = 0;
  // With threads > 0: threads is the most, and each init() / update() uses
  // fewer while other tasks on the machine compete for this process's CPUs
  // (one fewer per such task, at least 1; see the README, Threads and load).
  // Results do not depend on the team size.
  bool adaptive_threads = false;
  // Tracker parameters by name (`ilnet trackers --params` lists them): NAME
  // applies to every tracker built with these options, TRACKER.NAME to that
  // tracker only. create_tracker() throws ilnet::Error for a name the
  // tracker does not have or a bad value.
  std::map<std::string, std::string> params;
};

// The parameters a tracker takes by name, with their defaults; empty for
// trackers without any. Throws ilnet::Error for an unknown tracker.
struct TrackerParam {
  std::string name, default_value, help;
};
std::vector<TrackerParam> tracker_params(const std::string& tracker);

// Throws the ilnet::Error create_tracker() would throw for options.params,
// without building the tracker (which loads a CNN tracker's model). Checks
// the built-in trackers; a registered one's parameters are checked when it
// is built.
void check_tracker_params(const std::string& tracker, const TrackerOptions& options);

using TrackerMaker = std::function<std::unique_ptr<Tracker>(const TrackerOptions&)>;

// What the factory knows of a tracker without building one.
struct TrackerInfo {
  bool randomised = false;  // results depend on the seed: eval runs it --seeds times
  std::string score_note;   // why update() gives no score, for trackers that give none
  std::string backbone;     // CNN trackers: the backbone they run by default (eval loads its model once)
  std::string baseline;     // the tracker its stage times are set against (Table I's speed-up column)
};

// Adds a tracker to the factory under `name` (replacing one of that name), so
// that applications can plug their own trackers into track / eval. The info
// is all the evaluator learns without building one: a randomised tracker
// must say so (info.randomised defaults to false, and eval then runs it once).
void register_tracker(const std::string& name, TrackerMaker make, TrackerInfo info = {});

// The registration info of a tracker. Throws ilnet::Error for an unknown name.
TrackerInfo tracker_info(const std::string& name);

// Names create_tracker() accepts, in display order.
std::vector<std::string> tracker_names();

// The tracker used when none is named.
std::string default_tracker_name();

// Builds a tracker by name. Throws ilnet::Error naming the unknown name and
// the available ones, or on options.threads < 0.
std::unique_ptr<Tracker> create_tracker(const std::string& name, const TrackerOptions& options = {});

// tracker_info(name).randomised. Throws ilnet::Error for an unknown name.
bool is_randomised(const std::string& name);

// How a message prints a box: as given (0-based), or as box files and --init
// write it (1-based), for a box that came from one.
enum class BoxShown { kAsGiven, kAsInFile };

// Throws ilnet::Error unless box (0-based) is valid and overlaps a width x
// height frame. `what` names the box in the message (a file:line or
// "--init").
void check_init_box(const Box& box, int width, int height, const std::string& what,
                    BoxShown shown = BoxShown::kAsGiven);

}  // namespace ilnet
