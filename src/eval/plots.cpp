// OTB-style success and precision plots, drawn by gnuplot (Debian's
// gnuplot-nox, pngcairo terminal). The .dat and .gp files stay beside each PNG
// so a figure can be restyled without rerunning anything.
#include <fcntl.h>
#include <filesystem>
#include <spawn.h>
#include <sys/wait.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <set>
#include <sstream>

#include "ilnet/error.hpp"
#include "ilnet/output_files.hpp"
#include "ilnet/report.hpp"

namespace fs = std::filesystem;

extern char** environ;

namespace ilnet {

namespace {

struct Series {
  std::string label;
  const std::vector<double>* y;
  std::size_t style;  // the tracker's index: one colour per tracker in every figure
};

// Names in plots come from datasets and result folders, i.e. from outside: a
// newline in a gnuplot string would end the command and let the rest run as
// gnuplot (whose `!` runs a shell). Control characters become '?', and quotes
// are doubled inside a single-quoted string (which gnuplot never interprets).
std::string printable(const std::string& s) {
  std::string out;
  for (char c : s) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  return out;
}

std::string gnuplot_quote(const std::string& s) {
  std::string out = "'";
  for (char c : printable(s)) out += (c == '\'') ? std::string("''") : std::string(1, c);
  return out + "'";
}

// A file-name part made only of [A-Za-z0-9_-]: attribute codes come from the
// dataset and must not steer where files go.
std::string file_stem_part(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out.empty() ? std::string("_") : out;
}

void run_gnuplot(const fs::path& script) {
  const fs::path log = script.string() + ".log";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  // Absolute, so that a folder named "-x" is not taken for an option.
  std::string prog = "gnuplot", arg = fs::absolute(script).string();
  char* argv[] = {prog.data(), arg.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) fail(script, "cannot run gnuplot (install gnuplot-nox; scripts/setup.sh does)");
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::ifstream in(log);
    std::string first, line;
    while (std::getline(in, line))
      if (!line.empty()) { first = line; break; }
    fail(script, "gnuplot failed: " + first);
  }
  std::error_code ec;
  fs::remove(log, ec);
}

// gnuplot exits 0 even when it could not write the whole figure (a full
// disk): a PNG ends with its IEND chunk, so a cut one is caught and removed.
void check_png(const fs::path& png) {
  std::ifstream in(png, std::ios::binary | std::ios::ate);
  const std::streamoff size = in ? std::streamoff(in.tellg()) : 0;
  std::string tail(12, '\0');
  bool complete = false;
  if (size >= 20) {
    in.seekg(size - 12);
    complete = bool(in.read(tail.data(), 12)) && tail.compare(4, 4, "IEND") == 0;
  }
  if (!complete) {
    std::error_code ec;
    fs::remove(png, ec);
    fail(png, "gnuplot did not write the complete figure (disk full?)");
  }
}

void plot(const fs::path& dir, const std::string& stem, const std::string& title, const std::string& xlabel,
          const std::string& ylabel, const std::vector<double>& x, const std::vector<Series>& series,
          const std::string& key_position) {
  const fs::path dat = dir / (stem + ".dat"), gp = dir / (stem + ".gp"), png = dir / (stem + ".png");
  {
    std::ostringstream out;
    out << "# threshold";
    for (const auto& s : series) out << "\t" << printable(s.label);
    out << "\n" << std::setprecision(6);
    for (std::size_t i = 0; i < x.size(); ++i) {
      out << x[i];
      for (const auto& s : series) out << "\t" << (*s.y)[i];
      out << "\n";
    }
    write_text_file(dat, out.str());
  }
  {
    std::ostringstream out;
    out << "set terminal pngcairo size 900,680 font 'DejaVu Sans,13' noenhanced\n"
        << "set output " << gnuplot_quote(png.string()) << "\n"
        << "set title " << gnuplot_quote(title) << " font 'DejaVu Sans,15'\n"
        << "set xlabel " << gnuplot_quote(xlabel) << "\nset ylabel " << gnuplot_quote(ylabel) << "\n"
        << "set xrange [" << x.front() << ":" << x.back() << "]\nset yrange [0:1]\n"
        << "set grid lc rgb '#b0b0b0' dt 3\nset border lw 1.2\n"
        << "set key " << key_position << " Left reverse box opaque spacing 1.2 width 1\n";
    static const char* const kColors[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd",
                                          "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
    out << "plot ";
    for (std::size_t i = 0; i < series.size(); ++i) {
      out << (i ? ", \\\n     " : "") << gnuplot_quote(dat.string()) << " using 1:" << i + 2
          << " with lines lw 2.5 dt " << (series[i].style / 10) % 5 + 1 << " lc rgb '" << kColors[series[i].style % 10]
          << "' title "
          << gnuplot_quote(series[i].label);
    }
    out << "\n";
    write_text_file(gp, out.str());
  }
  run_gnuplot(gp);
  check_png(png);
}

std::vector<double> success_axis() {
  std::vector<double> x;
  for (int i = 0; i < kSuccessThresholds; ++i) x.push_back(success_threshold(i));
  return x;
}

std::string legend(const std::string& name, double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, " [%.3f]", value);
  return name + buf;
}

}  // namespace

void check_plot_folder(const fs::path& dir) {
  if (printable(dir.string()) != dir.string()) fail(dir, "plot folder names may not hold control characters");
}

void write_plots(const fs::path& dir, const std::vector<TrackerSummary>& trackers,
                 const std::vector<Annotation>& annotations) {
  check_plot_folder(dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) fail(dir, "cannot create folder: " + ec.message());
  const std::string n = " (" + std::to_string(annotations.size()) + " sequences)";

  auto style_of = [&](const TrackerSummary* t) { return std::size_t(t - trackers.data()); };
  auto sorted = [&](auto key) {
    std::vector<const TrackerSummary*> order;
    for (const auto& t : trackers) order.push_back(&t);
    std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return key(*a) > key(*b); });
    return order;
  };

  // Results for fewer sequences say so in their legend.
  auto name_of = [&](const TrackerSummary* t) {
    return t->missing_sequences.empty() ? t->name
                                        : t->name + " (" + std::to_string(t->sequences.size()) + " seq.)";
  };
  std::vector<Series> success;
  for (const auto* t : sorted([](const TrackerSummary& t) { return t.auc; }))
    success.push_back({legend(name_of(t), t->auc), &t->curves.success, style_of(t)});
  plot(dir, "success", "Success plots of OPE" + n, "Overlap threshold", "Success rate", success_axis(), success,
       "left bottom");

  std::vector<double> px;
  for (int i = 0; i < kPrecisionThresholds; ++i) px.push_back(i);
  std::vector<Series> precision;
  for (const auto* t : sorted([](const TrackerSummary& t) { return t.precision20; }))
    precision.push_back({legend(name_of(t), t->precision20), &t->curves.precision, style_of(t)});
  plot(dir, "precision", "Precision plots of OPE" + n, "Location error threshold", "Precision", px, precision,
       "right bottom");

  std::set<std::string> stems;
  for (const auto& code : attribute_codes(annotations)) {
    std::string stem = "success_" + file_stem_part(code);
    while (!stems.insert(stem).second) stem += "_";  // two codes that differ only in unsafe characters
    const auto count = std::count_if(annotations.begin(), annotations.end(), [&](const Annotation& a) {
      return std::count(a.attributes.begin(), a.attributes.end(), code) > 0;
    });
    std::vector<Series> series;
    auto auc_of = [&](const TrackerSummary& t) {
      const auto it = t.attributes.find(code);
      return it == t.attributes.end() ? -1.0 : it->second.auc();
    };
    for (const auto* t : sorted(auc_of))  // a tracker without results for such sequences is left out
      if (t->attributes.count(code))
        series.push_back({legend(name_of(t), auc_of(*t)), &t->attributes.at(code).success, style_of(t)});
    plot(dir, stem, "Success plots of OPE - " + attribute_name(code) + " (" + std::to_string(count) + ")",
         "Overlap threshold", "Success rate", success_axis(), series, "left bottom");
  }
}

}  // namespace ilnet
