// Videos and snapshots of a localization trial: turns what a LocalizationTrial reports after
// every filter update (TrialFrame) into a TopDownScene (render/topdown_renderer.h), and records
// those scenes as an H.264 MP4 and PNG snapshots at chosen iterations (the paper's figures
// 10-12). Without a recorder passed as the trial's observer, nothing here runs: a trial pays
// nothing for rendering it does not ask for.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "localization/landmark_map.h"
#include "render/topdown_renderer.h"
#include "render/video_writer.h"
#include "robot/rgbd_frame.h"
#include "sim/localization_trial.h"
#include "worlds/occupancy_grid.h"

namespace semloc {

// The world-frame endpoints of the valid beams of `sim`'s last scan, taken from the robot's
// true pose at that scan (what the robot really saw). Reuses `out`.
void ScanEndpointsWorld(const Simulation& sim, std::vector<Vec2>* out);

// The scene of one trial frame. `scan_buffer` holds the scan endpoints the scene points at
// (keep it alive while the scene is used); `camera` is optional (the inset).
TopDownScene MakeTopDownScene(const TrialFrame& frame, const OccupancyGrid& grid,
                              const LandmarkMap* landmarks, const std::string& method,
                              std::vector<Vec2>* scan_buffer, const RgbdFrame* camera = nullptr);

struct TrialVideoOptions {
  std::string video_path;                // empty: no video
  double fps = 10.0;                     // one video frame per filter update
  std::string snapshot_dir;              // empty: no snapshots
  std::vector<int> snapshot_iterations;  // filter updates to save as PNG (--at I,J,K)
  std::string snapshot_prefix;           // file name prefix; empty: the method name
  TopDownRenderParams render;            // frame size (default 1280x720) and style
};

class TrialRecorder {
 public:
  // Opens the video (its folder is created) and checks the snapshot folder now, so a bad path
  // fails before the trial runs: InputError naming the path, std::runtime_error without an
  // H.264 encoder, EglError without an EGL context.
  TrialRecorder(const OccupancyGrid& grid, const LandmarkMap* landmarks, std::string method,
                const TrialVideoOptions& options);
  ~TrialRecorder();
  TrialRecorder(const TrialRecorder&) = delete;
  TrialRecorder& operator=(const TrialRecorder&) = delete;

  // The trial's observer: calls Record. The recorder must outlive the trial's Run().
  TrialObserver Observer() {
    return [this](const TrialFrame& f) { Record(f); };
  }
  // Renders the frame, appends it to the video and writes a snapshot when its iteration is
  // listed.
  void Record(const TrialFrame& frame);
  // The camera frame to inset from now on (null: no inset); it must stay valid while used.
  void SetCamera(const RgbdFrame* camera) { camera_ = camera; }
  // Finishes the video (renamed into place). Without it the destructor leaves no video.
  void Close();

  int frames_recorded() const { return frames_; }
  const std::vector<std::string>& snapshots_written() const { return snapshots_; }
  const TopDownRenderer& renderer() const { return renderer_; }

 private:
  const OccupancyGrid& grid_;
  const LandmarkMap* landmarks_;
  std::string method_;
  TrialVideoOptions options_;
  TopDownRenderer renderer_;
  std::unique_ptr<Mp4VideoWriter> video_;
  const RgbdFrame* camera_ = nullptr;
  std::vector<Vec2> scan_;
  std::vector<std::string> snapshots_;
  int frames_ = 0;
};

// Two trials from the same start side by side in one video (e.g. amcl | semantic+). Trials
// run one after the other, so the left one's panels are kept (PNG-compressed, a few tens of
// kB each) until the right one renders; a trial that ends first holds its last panel.
// Snapshots are of the composed frame, at the listed iterations of either trial.
class SideBySideRecorder {
 public:
  // options.render's width is the whole frame's (each panel is half of it; width/2 even).
  SideBySideRecorder(const OccupancyGrid& grid, const LandmarkMap* landmarks,
                     std::string left_method, std::string right_method,
                     const TrialVideoOptions& options);
  ~SideBySideRecorder();
  SideBySideRecorder(const SideBySideRecorder&) = delete;
  SideBySideRecorder& operator=(const SideBySideRecorder&) = delete;

  // Run the left trial with LeftObserver(), then the right one with RightObserver().
  TrialObserver LeftObserver() {
    return [this](const TrialFrame& f) { RecordLeft(f); };
  }
  TrialObserver RightObserver() {
    return [this](const TrialFrame& f) { RecordRight(f); };
  }
  void RecordLeft(const TrialFrame& frame);
  void RecordRight(const TrialFrame& frame);
  void SetCamera(const RgbdFrame* camera) { camera_ = camera; }
  // Writes the left panels the right trial did not reach, then finishes the video.
  void Close();

  int frames_recorded() const { return frames_; }
  const std::vector<std::string>& snapshots_written() const { return snapshots_; }

 private:
  void Emit(const cv::Mat& left, const cv::Mat& right, int iteration);

  const OccupancyGrid& grid_;
  const LandmarkMap* landmarks_;
  std::string left_method_, right_method_;
  TrialVideoOptions options_;
  TopDownRenderer renderer_;
  std::unique_ptr<Mp4VideoWriter> video_;
  const RgbdFrame* camera_ = nullptr;
  std::vector<Vec2> scan_;
  std::vector<std::vector<uchar>> left_panels_;  // PNG
  std::vector<int> left_iterations_;
  size_t next_left_ = 0;
  cv::Mat last_left_, last_right_, frame_;
  std::vector<std::string> snapshots_;
  int frames_ = 0;
  bool closed_ = false;
};

}  // namespace semloc
