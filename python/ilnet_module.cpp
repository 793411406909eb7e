// The Python module's native part (ilnet._ilnet): a thin layer over the C++
// API. Boxes cross in box-file coordinates (1-based, as OTB writes them), so
// a toolkit passes its ground-truth line and gets back what `ilnet track -o`
// writes; frames are HxWx3 uint8 arrays, BGR unless rgb=True. init/update
// release the GIL.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "ilnet/ilnet.hpp"

namespace py = pybind11;

namespace {

using FileBox = std::tuple<double, double, double, double>;

ilnet::Box to_box(const FileBox& b) {
  const auto [x, y, w, h] = b;
  return {x, y, w, h};
}
FileBox to_tuple(const ilnet::Box& b) { return {b.x, b.y, b.w, b.h}; }

// A frame as a cv::Mat over the array's memory (no copy for C-contiguous BGR;
// an RGB frame is converted into `storage`). The array must stay alive.
cv::Mat frame_of(const py::array& array, bool rgb, cv::Mat& storage) {
  if (array.ndim() != 3 || array.shape(2) != 3)
    throw ilnet::Error("frame: expected an HxWx3 array, got " + std::to_string(array.ndim()) + " dimensions" +
                       (array.ndim() == 3 ? " with " + std::to_string(array.shape(2)) + " channels" : ""));
  if (!py::isinstance<py::array_t<std::uint8_t>>(array))  // the dtype itself, not a cast of it
    throw ilnet::Error("frame: expected uint8 pixels, got dtype " + std::string(py::str(array.dtype())));
  if (array.shape(0) == 0 || array.shape(1) == 0) throw ilnet::Error("frame: the image is empty");
  const auto contiguous = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(array);
  cv::Mat view(int(array.shape(0)), int(array.shape(1)), CV_8UC3, const_cast<std::uint8_t*>(contiguous.data()));
  if (rgb) {
    cv::cvtColor(view, storage, cv::COLOR_RGB2BGR);
    return storage;
  }
  if (contiguous.ptr() != array.ptr()) {  // a strided view was copied: keep the copy
    view.copyTo(storage);
    return storage;
  }
  return view;
}

// An immutable network shared by trackers (ilnet::Model).
struct PyModel {
  std::shared_ptr<const ilnet::Model> model;
};

// One tracker; init/update run without the GIL.
class PyTracker {
 public:
  PyTracker(const std::string& name, std::uint64_t seed, const std::map<std::string, std::string>& params,
            const std::string& backbone, const std::string& models_dir, int threads, const PyModel* model) {
    ilnet::TrackerOptions o(seed, backbone, {}, threads, false);
    o.params = params;
    o.models_dir = models_dir;
    if (model) o.model = model->model;
    {
      py::gil_scoped_release release;
      tracker_ = ilnet::create_tracker(name, o);  // an unknown name: the error lists the known ones
    }
    info_ = ilnet::tracker_info(name);
  }
  void init(const py::array& frame, const FileBox& box, bool rgb) {
    cv::Mat storage;
    const cv::Mat image = frame_of(frame, rgb, storage);
    const ilnet::Box start = ilnet::from_otb(to_box(box));
    ilnet::check_init_box(start, image.cols, image.rows, "init box", ilnet::BoxShown::kAsInFile);
    py::gil_scoped_release release;
    tracker_->init(image, start);
    size_ = image.size();
  }
  py::dict update(const py::array& frame, bool rgb) {
    if (size_.empty()) throw ilnet::Error(tracker_->name() + ": update() called before init()");
    cv::Mat storage;
    const cv::Mat image = frame_of(frame, rgb, storage);
    if (image.size() != size_)
      throw ilnet::Error("frame: " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         " differs from the init frame's " + std::to_string(size_.width) + "x" +
                         std::to_string(size_.height));
    ilnet::TrackResult r;
    {
      py::gil_scoped_release release;
      r = tracker_->update(image);
    }
    py::dict out;
    out["box"] = to_tuple(ilnet::to_otb(r.box));
    out["score"] = r.score ? py::object(py::float_(*r.score)) : py::object(py::none());
    out["located"] = r.located;
    return out;
  }
  std::string name() const { return tracker_->name(); }
  bool randomised() const { return info_.randomised; }
  bool provides_score() const { return tracker_->provides_score(); }
  std::map<std::string, double> stage_times() const {
    const auto* d = tracker_->diagnostics();
    return d ? d->stage_times() : ilnet::StageTimes();
  }
  // The last update()'s candidate score maps, each a dict: name, probability
  // (rows x cols float32 copy, NaN where no candidate was scored) and area
  // (the image area the grid covers, in box-file coordinates).
  py::list score_maps() const {
    py::list out;
    const auto* d = tracker_->diagnostics();
    if (!d) return out;
    for (const auto& m : d->score_maps()) {
      py::array_t<float> probability({m.probability.rows, m.probability.cols});
      for (int r = 0; r < m.probability.rows; ++r)
        std::copy_n(m.probability.ptr<float>(r), m.probability.cols, probability.mutable_data(r, 0));
      py::dict map;
      map["name"] = m.name;
      map["probability"] = probability;
      map["area"] = to_tuple(ilnet::to_otb(m.area));
      out.append(map);
    }
    return out;
  }

 private:
  ilnet::TrackerInfo info_;
  std::unique_ptr<ilnet::Tracker> tracker_;
  cv::Size size_;
};

py::object json_loads(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

}  // namespace

PYBIND11_MODULE(_ilnet, m) {
  m.doc() = "ilnet: CNN single-object trackers (ILNET, MDNet_N) on the CPU";
  static py::exception<ilnet::Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ilnet::Error& e) {
      error(e.what());
    }
  });

  py::class_<PyModel>(m, "Model")
      .def_property_readonly("name", [](const PyModel& m) { return m.model->info().name; })
      .def_property_readonly("description", [](const PyModel& m) { return m.model->info().description; })
      .def_property_readonly("source", [](const PyModel& m) { return m.model->info().source; });
  m.def(
      "load_model",
      [](const std::string& name, const std::string& model_path, const std::filesystem::path& models_dir) {
        py::gil_scoped_release release;
        return PyModel{ilnet::load_model(name, model_path, models_dir)};
      },
      py::arg("name"), py::arg("model_path") = "", py::arg("models_dir") = "");

  py::class_<PyTracker>(m, "Tracker")
      .def(py::init<const std::string&, std::uint64_t, const std::map<std::string, std::string>&,
                    const std::string&, const std::string&, int, const PyModel*>(),
           py::arg("name"), py::arg("seed"), py::arg("params"), py::arg("backbone"), py::arg("models_dir"),
           py::arg("threads"), py::arg("model").none(true))
      .def("init", &PyTracker::init, py::arg("frame"), py::arg("box"), py::arg("rgb") = false)
      .def("update", &PyTracker::update, py::arg("frame"), py::arg("rgb") = false)
      .def_property_readonly("name", &PyTracker::name)
      .def_property_readonly("randomised", &PyTracker::randomised)
      .def_property_readonly("provides_score", &PyTracker::provides_score)
      .def("stage_times", &PyTracker::stage_times)
      .def("score_maps", &PyTracker::score_maps);

  m.def("tracker_names", &ilnet::tracker_names);
  m.def("default_tracker_name", &ilnet::default_tracker_name);
  m.def("tracker_params", [](const std::string& tracker) {
    std::map<std::string, std::pair<std::string, std::string>> out;
    for (const auto& p : ilnet::tracker_params(tracker)) out[p.name] = {p.default_value, p.help};
    return out;
  });
  m.def("is_randomised", &ilnet::is_randomised);
  m.def("default_models_dir", &ilnet::default_models_dir);
  m.def("read_box_file", [](const std::filesystem::path& file) {
    std::vector<FileBox> out;
    for (const auto& b : ilnet::read_box_file(file)) out.push_back(to_tuple(ilnet::to_otb(b)));
    return out;
  });
  m.def("format_box", [](const FileBox& b) { return ilnet::format_box(to_box(b)); });
  m.def(
      "score",
      [](const std::map<std::string, std::filesystem::path>& results, const std::filesystem::path& dataset,
         const std::vector<std::string>& sequences, bool strict, const std::string& format) {
        std::vector<std::string> warnings;
        const auto annotations = ilnet::load_annotations(dataset, sequences, ilnet::parse_dataset_format(format));
        std::vector<std::pair<std::string, std::filesystem::path>> named(results.begin(), results.end());
        const auto summaries = ilnet::score_results(named, annotations, strict, warnings);
        py::dict out = json_loads(ilnet::summary_json(summaries, annotations));
        out["warnings"] = warnings;
        return out;
      },
      py::arg("results"), py::arg("dataset"), py::arg("sequences") = std::vector<std::string>{},
      py::arg("strict") = false, py::arg("format") = "auto");
  m.def(
      "evaluate",
      [](const std::filesystem::path& dataset, const std::vector<std::string>& trackers,
         const std::filesystem::path& out, const std::vector<std::string>& sequences, int seeds,
         std::uint64_t first_seed, int jobs, int threads, const std::map<std::string, std::string>& params,
         const std::string& backbone, const std::string& models_dir,
         const std::map<std::string, std::filesystem::path>& external, bool resume, int shard, int shards,
         const std::vector<std::filesystem::path>& merge, const std::string& format,
         const std::vector<std::string>& exports) {
        ilnet::EvalOptions o;
        o.format = ilnet::parse_dataset_format(format), o.exports = exports;
        o.dataset = dataset, o.trackers = trackers, o.out = out, o.sequences = sequences;
        o.seeds = seeds, o.first_seed = first_seed, o.jobs = jobs, o.threads = threads;
        o.params = params, o.backbone = backbone, o.models_dir = models_dir;
        o.resume = resume, o.shard = shard, o.shards = shards, o.merge = merge;
        for (const auto& e : external) o.external.push_back(e);
        ilnet::EvalReport report;
        {
          py::gil_scoped_release release;
          // As the CLI: OpenCV's pool is parallel over sequences, not inside a tracker.
          const int opencv_threads = cv::getNumThreads();
          if (jobs > 1) cv::setNumThreads(1);
          try {
            report = ilnet::run_evaluation(o);
          } catch (...) {
            cv::setNumThreads(opencv_threads);
            throw;
          }
          cv::setNumThreads(opencv_threads);
        }
        return json_loads(ilnet::summary_json(report.trackers, report.annotations, report.failed));
      },
      py::arg("dataset"), py::arg("trackers"), py::arg("out"), py::arg("sequences") = std::vector<std::string>{},
      py::arg("seeds") = 1, py::arg("first_seed") = 0, py::arg("jobs") = 1, py::arg("threads") = 0,
      py::arg("params") = std::map<std::string, std::string>{}, py::arg("backbone") = "",
      py::arg("models_dir") = "", py::arg("external") = std::map<std::string, std::filesystem::path>{},
      py::arg("resume") = false, py::arg("shard") = 1, py::arg("shards") = 1,
      py::arg("merge") = std::vector<std::filesystem::path>{}, py::arg("format") = "auto",
      py::arg("exports") = std::vector<std::string>{});
}
