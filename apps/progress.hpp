#pragma once
// A one-line progress bar on stderr, drawn only when stderr is a terminal.
// (Debian has no C++ progress-bar library; this is the whole of it.)
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <string>

namespace ilnet::app {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label, bool enabled = true)
      : label_(std::move(label)), enabled_(enabled && isatty(STDERR_FILENO)) {}
  ~ProgressBar() { finish(); }

  void update(std::size_t done, std::optional<std::size_t> total) {
    if (!enabled_) return;
    const auto now = Clock::now();
    if (done > 1 && now - last_ < std::chrono::milliseconds(100) && (!total || done < *total)) return;
    last_ = now;
    if (done == 1) start_ = now;
    const double secs = std::chrono::duration<double>(now - start_).count();
    const double fps = (done > 1 && secs > 0) ? (done - 1) / secs : 0;
    if (total && *total > 0) {
      const int width = 30, filled = int(width * std::min<double>(1.0, double(done) / *total));
      std::fprintf(stderr, "\r%s [%s%s] %zu/%zu  %.1f fps ", label_.c_str(), std::string(filled, '#').c_str(),
                   std::string(width - filled, ' ').c_str(), done, *total, fps);
    } else {
      std::fprintf(stderr, "\r%s %zu frames  %.1f fps ", label_.c_str(), done, fps);
    }
    std::fflush(stderr);
    drawn_ = true;
  }

  // Prints a line on stderr without garbling the bar (which is redrawn on the next update).
  void print_line(const std::string& line) {
    if (drawn_) std::fputs("\r\033[K", stderr);
    std::fprintf(stderr, "%s\n", line.c_str());
    drawn_ = false;
  }

  void finish() {
    if (drawn_) std::fputc('\n', stderr);
    drawn_ = false;
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::string label_;
  bool enabled_;
  bool drawn_ = false;
  Clock::time_point start_ = Clock::now(), last_{};
};

}  // namespace ilnet::app
