// Frame sources: image lists, videos and cameras.
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "ilnet/data.hpp"
#include "ilnet/error.hpp"
#include "data/video_file.hpp"

namespace fs = std::filesystem;

namespace ilnet {

namespace {

// Grey and 4-channel images become BGR; 16-bit images are not frames.
void to_bgr8(cv::Mat& frame, const fs::path& origin) {
  if (frame.depth() != CV_8U) fail(origin, "unsupported pixel depth (expected 8-bit images)");
  if (frame.channels() == 1) cv::cvtColor(frame, frame, cv::COLOR_GRAY2BGR);
  else if (frame.channels() == 4) cv::cvtColor(frame, frame, cv::COLOR_BGRA2BGR);
}

// A JPEG whose end-of-image marker is missing was cut short (a partial copy
// or download); libjpeg still decodes it, filling the rest with grey. The
// marker may be followed by a few padding bytes, so the last KiB is searched.
bool is_truncated_jpeg(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  unsigned char magic[2] = {};
  if (!in.read(reinterpret_cast<char*>(magic), 2) || magic[0] != 0xFF || magic[1] != 0xD8) return false;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  const std::streamoff tail = std::min<std::streamoff>(size, 1024);
  std::string bytes(std::size_t(tail), '\0');
  in.seekg(size - tail);
  if (!in.read(bytes.data(), tail)) return false;
  return bytes.find("\xFF\xD9") == std::string::npos;
}

class ImageListSource : public FrameSource {
 public:
  explicit ImageListSource(std::vector<fs::path> files) : files_(std::move(files)) {}
  bool next(cv::Mat& frame) override {
    if (index_ >= files_.size()) return false;
    const fs::path& file = files_[index_++];
    std::error_code ec;
    if (!fs::exists(file, ec)) fail(file, "frame is missing");
    frame = cv::imread(file.string(), cv::IMREAD_COLOR);
    if (frame.empty()) fail(file, "frame cannot be read or decoded as an image");
    warning_.clear();
    if (is_truncated_jpeg(file)) warning_ = file.string() + ": JPEG is cut short (no end marker); decoded what is there";
    if (!first_size_.empty() && frame.size() != first_size_)
      fail(file, "frame is " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + ", earlier frames are " +
                     std::to_string(first_size_.width) + "x" + std::to_string(first_size_.height));
    first_size_ = frame.size();
    to_bgr8(frame, file);
    return true;
  }
  std::optional<std::size_t> size() const override { return files_.size(); }
  std::string frame_warning() const override { return warning_; }

 private:
  std::vector<fs::path> files_;
  std::string warning_;
  std::size_t index_ = 0;
  cv::Size first_size_;
};

class CaptureSource : public FrameSource {
 public:
  CaptureSource(cv::VideoCapture capture, fs::path origin, bool known_length)
      : capture_(std::move(capture)), origin_(std::move(origin)) {
    const double count = capture_.get(cv::CAP_PROP_FRAME_COUNT);
    if (known_length && count > 0) count_ = std::size_t(count);
    fps_ = capture_.get(cv::CAP_PROP_FPS);
  }
  bool next(cv::Mat& frame) override {
    if (!capture_.read(frame) || frame.empty()) {
      if (read_ == 0) fail(origin_, "contains no readable frame");
      return false;
    }
    ++read_;
    to_bgr8(frame, origin_);
    return true;
  }
  std::optional<std::size_t> size() const override { return count_; }
  double fps() const override { return fps_ > 0 ? fps_ : 0; }

 private:
  cv::VideoCapture capture_;
  fs::path origin_;
  std::optional<std::size_t> count_;
  double fps_ = 0;
  std::size_t read_ = 0;
};

}  // namespace

cv::VideoCapture open_video_file(const fs::path& file) {
  // FFmpeg only: it reads every common container, and OpenCV's other file
  // backend here (GStreamer) is slow to give up on a non-video and leaks.
  return cv::VideoCapture(file.string(), cv::CAP_FFMPEG);
}

std::unique_ptr<FrameSource> open_frames(const Sequence& sequence) {
  if (!sequence.video.empty()) {
    cv::VideoCapture capture = open_video_file(sequence.video);
    if (!capture.isOpened()) fail(sequence.video, "cannot be opened as a video");
    return std::make_unique<CaptureSource>(std::move(capture), sequence.video, true);
  }
  if (sequence.frames.empty()) fail(sequence.root, "sequence has no frames");
  return std::make_unique<ImageListSource>(sequence.frames);
}

std::unique_ptr<FrameSource> open_camera(int index) {
  cv::VideoCapture capture(index, cv::CAP_V4L2);  // Linux cameras; avoids probing other backends
  const fs::path origin = "camera " + std::to_string(index);
  if (!capture.isOpened()) fail(origin, "cannot be opened");
  return std::make_unique<CaptureSource>(std::move(capture), origin, false);
}

}  // namespace ilnet
