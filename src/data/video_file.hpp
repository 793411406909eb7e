#pragma once
// Video files through OpenCV (internal: keeps videoio out of the public headers).
#include <filesystem>

#include <opencv2/videoio.hpp>

namespace ilnet {

// Opens a video file with OpenCV's FFmpeg backend. The result is not opened when
// the file is not a readable video. (FFmpeg may log to stderr; an application
// that wants it quiet sets FFmpeg's log level, as the ilnet CLI does.)
cv::VideoCapture open_video_file(const std::filesystem::path& file);

}  // namespace ilnet
