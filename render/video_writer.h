// H.264 MP4 videos that play in a browser, and PNG snapshots, both written whole or not at all
// (CONTRACT.md): frames go to a temporary file beside the target, renamed on Close().
//
// Encoding is OpenCV's VideoWriter on its FFmpeg backend with fourcc avc1 (libx264 on
// Debian); FFmpeg's libx264 wrapper gets yuv420p from OpenCV, which is what browsers decode,
// and yuv420p needs even frame sizes.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace cv {
class VideoWriter;
}  // namespace cv

namespace semloc {

// Creates the folder `dir` (and its parents) when missing and checks that a file can be
// created in it. Throws InputError naming the folder when it cannot be created or written.
void EnsureWritableDirectory(const std::string& dir);

class Mp4VideoWriter {
 public:
  // Opens `path` (its folder is created when missing) for width x height BGR frames at `fps`.
  // Throws InputError naming the path for an unwritable location or odd/invalid sizes, and
  // std::runtime_error when OpenCV has no H.264 (avc1) encoder in its FFmpeg backend.
  Mp4VideoWriter(const std::string& path, int width, int height, double fps = 10.0);
  // Without Close(): the temporary file is removed and `path` is not touched.
  ~Mp4VideoWriter();
  Mp4VideoWriter(const Mp4VideoWriter&) = delete;
  Mp4VideoWriter& operator=(const Mp4VideoWriter&) = delete;

  // Appends one 8-bit BGR frame of the writer's size (std::invalid_argument otherwise).
  void Write(const cv::Mat& bgr);
  // Finishes the file and renames it to path(). Throws std::runtime_error naming the path when
  // no frame was written or the rename fails (the temporary file is removed then).
  void Close();

  const std::string& path() const { return path_; }
  int width() const { return width_; }
  int height() const { return height_; }
  double fps() const { return fps_; }
  int frames_written() const { return frames_; }
  bool is_open() const { return writer_ != nullptr; }

 private:
  void Discard();

  std::string path_, temp_path_;
  int width_ = 0, height_ = 0;
  double fps_ = 10.0;
  int frames_ = 0;
  std::unique_ptr<cv::VideoWriter> writer_;
};

// "DIR/PREFIX_0023.png": the file name of the snapshot at `iteration`.
std::string SnapshotPath(const std::string& dir, const std::string& prefix, int iteration);
// Writes `image` as SnapshotPath(dir, prefix, iteration) atomically (the folder is created when
// missing; InputError when it cannot be) and returns that path.
std::string WriteSnapshot(const cv::Mat& image, const std::string& dir, const std::string& prefix,
                          int iteration);

}  // namespace semloc
