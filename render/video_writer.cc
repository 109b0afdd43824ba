#include "render/video_writer.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <system_error>

#include "render/world_render.h"
#include "worlds/input_error.h"

namespace semloc {

namespace fs = std::filesystem;

namespace {

uint64_t ReadBe(const std::string& b, size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | static_cast<uint8_t>(b[at + i]);
  return v;
}

void WriteBe(std::string& b, size_t at, uint64_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i, v >>= 8) b[at + i] = static_cast<char>(v & 0xff);
}

struct Box {
  size_t begin = 0, end = 0, header = 8;
  std::string type;
};

// The boxes of an ISO BMFF byte range [begin, end); false when they do not tile it.
bool ParseBoxes(const std::string& b, size_t begin, size_t end, std::vector<Box>* out) {
  out->clear();
  for (size_t at = begin; at < end;) {
    if (end - at < 8) return false;
    Box box;
    box.begin = at;
    uint64_t size = ReadBe(b, at, 4);
    box.type = b.substr(at + 4, 4);
    if (size == 1) {
      if (end - at < 16) return false;
      size = ReadBe(b, at + 8, 8);
      box.header = 16;
    } else if (size == 0) {
      size = end - at;
    }
    if (size < box.header || size > end - at) return false;
    box.end = at + size;
    out->push_back(box);
    at = box.end;
  }
  return true;
}

// Adds `shift` to every chunk offset (stco, co64) under the container box's range.
bool ShiftChunkOffsets(std::string& b, size_t begin, size_t end, uint64_t shift) {
  std::vector<Box> boxes;
  if (!ParseBoxes(b, begin, end, &boxes)) return false;
  for (const Box& box : boxes) {
    const size_t body = box.begin + box.header;
    if (box.type == "trak" || box.type == "mdia" || box.type == "minf" || box.type == "stbl") {
      if (!ShiftChunkOffsets(b, body, box.end, shift)) return false;
    } else if (box.type == "stco" || box.type == "co64") {
      const int bytes = box.type == "stco" ? 4 : 8;
      if (box.end - body < 8) return false;
      const uint64_t n = ReadBe(b, body + 4, 4);
      if (n * bytes > box.end - body - 8) return false;
      for (uint64_t i = 0; i < n; ++i) {
        const size_t at = body + 8 + i * bytes;
        const uint64_t v = ReadBe(b, at, bytes) + shift;
        if (bytes == 4 && v > 0xffffffffull) return false;
        WriteBe(b, at, v, bytes);
      }
    }
  }
  return true;
}

// Moves the index (moov) in front of the media data (mdat), as FFmpeg's "-movflags faststart"
// does, so a browser can start playing a video served without range requests before it has
// all of it. OpenCV's writer cannot ask FFmpeg for it. Leaves the file as it is (a valid MP4
// with the index at the end) when its layout is not the expected one.
void MoveIndexToFront(const std::string& path) {
  std::string b;
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) return;
    b.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::vector<Box> top;
  if (!ParseBoxes(b, 0, b.size(), &top)) return;
  int moov = -1, mdat = -1;
  for (size_t i = 0; i < top.size(); ++i) {
    if (top[i].type == "moov" && moov < 0) moov = static_cast<int>(i);
    if (top[i].type == "mdat" && mdat < 0) mdat = static_cast<int>(i);
  }
  if (moov < 0 || mdat < 0 || moov < mdat) return;
  std::string index = b.substr(top[moov].begin, top[moov].end - top[moov].begin);
  if (!ShiftChunkOffsets(index, top[moov].header, index.size(), index.size())) return;
  std::string out;
  out.reserve(b.size());
  out.append(b, 0, top[mdat].begin);
  out.append(index);
  for (size_t i = mdat; i < top.size(); ++i) {
    if (static_cast<int>(i) != moov) out.append(b, top[i].begin, top[i].end - top[i].begin);
  }
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(out.data(), static_cast<std::streamsize>(out.size()));
  if (!f) throw std::runtime_error(path + ": cannot rewrite the video's index");
}

}  // namespace

void EnsureWritableDirectory(const std::string& dir) {
  const fs::path d = dir.empty() ? fs::path(".") : fs::path(dir);
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec || !fs::is_directory(d)) {
    throw InputError(
        d.string(), 0, "",
        "cannot create the output folder" + (ec ? ": " + ec.message() : std::string()));
  }
  // Creating a file is the only reliable test (permissions, read-only mounts, /proc).
  const fs::path probe = d / (".semloc_write_probe_" + std::to_string(::getpid()));
  {
    std::ofstream f(probe, std::ios::binary);
    if (!f) throw InputError(d.string(), 0, "", "the output folder is not writable");
  }
  fs::remove(probe, ec);
}

Mp4VideoWriter::Mp4VideoWriter(const std::string& path, int width, int height, double fps)
    : path_(path), width_(width), height_(height), fps_(fps) {
  if (width < 16 || height < 16 || width % 2 || height % 2) {
    throw InputError(path, 0, "",
                     "video frames must have even width and height >= 16 (got " +
                         std::to_string(width) + "x" + std::to_string(height) + ")");
  }
  if (!(fps > 0.0 && fps <= 240.0)) {
    throw InputError(path, 0, "", "video frame rate must be within (0, 240]");
  }
  const fs::path target(path);
  EnsureWritableDirectory(target.parent_path().string());
  // The temporary name keeps the .mp4 extension: FFmpeg picks the container from it.
  fs::path temp = target;
  temp.replace_filename("." + target.filename().string() + ".part" + std::to_string(::getpid()) +
                        ".mp4");
  temp_path_ = temp.string();
  writer_ = std::make_unique<cv::VideoWriter>();
  const bool ok =
      writer_->open(temp_path_, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('a', 'v', 'c', '1'), fps,
                    cv::Size(width, height), true);
  if (!ok || !writer_->isOpened()) {
    Discard();
    throw std::runtime_error(path +
                             ": cannot open an H.264 (avc1) encoder: OpenCV's FFmpeg backend "
                             "needs libx264 (Debian: libavcodec59 with libx264)");
  }
}

Mp4VideoWriter::~Mp4VideoWriter() { Discard(); }

void Mp4VideoWriter::Discard() {
  if (writer_) {
    writer_->release();
    writer_.reset();
  }
  if (!temp_path_.empty()) {
    std::error_code ec;
    fs::remove(temp_path_, ec);
  }
}

void Mp4VideoWriter::Write(const cv::Mat& bgr) {
  if (!writer_) throw std::logic_error(path_ + ": video already closed");
  if (bgr.type() != CV_8UC3 || bgr.cols != width_ || bgr.rows != height_) {
    throw std::invalid_argument(path_ + ": frame must be 8-bit BGR " + std::to_string(width_) +
                                "x" + std::to_string(height_));
  }
  writer_->write(bgr);
  ++frames_;
}

void Mp4VideoWriter::Close() {
  if (!writer_) return;
  writer_->release();
  writer_.reset();
  if (frames_ == 0) {
    Discard();
    throw std::runtime_error(path_ + ": no video frame was written");
  }
  std::error_code ec;
  if (!fs::exists(temp_path_) || fs::file_size(temp_path_, ec) == 0) {
    Discard();
    throw std::runtime_error(path_ + ": the encoder wrote nothing");
  }
  try {
    MoveIndexToFront(temp_path_);
  } catch (const std::exception&) {
    Discard();
    throw;
  }
  fs::rename(temp_path_, path_, ec);
  if (ec) {
    Discard();
    throw std::runtime_error(path_ + ": cannot rename the finished video: " + ec.message());
  }
  temp_path_.clear();
}

std::string SnapshotPath(const std::string& dir, const std::string& prefix, int iteration) {
  char name[32];
  std::snprintf(name, sizeof(name), "_%04d.png", iteration);
  return (fs::path(dir) / (prefix + name)).string();
}

std::string WriteSnapshot(const cv::Mat& image, const std::string& dir, const std::string& prefix,
                          int iteration) {
  EnsureWritableDirectory(dir);
  const std::string path = SnapshotPath(dir, prefix, iteration);
  SavePng(image, path);
  return path;
}

}  // namespace semloc
