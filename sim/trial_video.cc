#include "sim/trial_video.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "worlds/input_error.h"

namespace semloc {

namespace {

// Whether a snapshot is asked for at this iteration (never during a look-around).
bool Listed(const std::vector<int>& iterations, int iteration) {
  return iteration >= 0 &&
         std::find(iterations.begin(), iterations.end(), iteration) != iterations.end();
}

std::unique_ptr<Mp4VideoWriter> OpenVideo(const TrialVideoOptions& o) {
  if (o.video_path.empty()) return nullptr;
  return std::make_unique<Mp4VideoWriter>(o.video_path, o.render.width, o.render.height, o.fps);
}

TopDownRenderParams HalfPanel(TopDownRenderParams p) {
  if (p.width % 4 != 0) {
    throw InputError(
        "side-by-side video", 0, "width",
        "must be a multiple of 4 (two panels of even width), got " + std::to_string(p.width));
  }
  p.width /= 2;
  return p;
}

}  // namespace

void ScanEndpointsWorld(const Simulation& sim, std::vector<Vec2>* out) {
  out->clear();
  const LaserScan& scan = sim.LastScan();
  const Pose2 sensor = sim.TruePose().Compose(scan.sensor_pose);
  for (size_t i = 0; i < scan.ranges_m.size(); ++i) {
    if (!scan.Valid(i)) continue;
    const double a = scan.BeamAngle(i), r = scan.ranges_m[i];
    out->push_back(sensor.Transform({r * std::cos(a), r * std::sin(a)}));
  }
}

TopDownScene MakeTopDownScene(const TrialFrame& f, const OccupancyGrid& grid,
                              const LandmarkMap* landmarks, const std::string& method,
                              std::vector<Vec2>* scan_buffer, const RgbdFrame* camera) {
  TopDownScene s;
  s.grid = &grid;
  s.landmarks = landmarks;
  s.camera = camera;
  s.hud.method = method;
  s.hud.iteration = f.iteration;
  s.hud.sim_time_s = f.sim_time_s;
  if (f.filter) {
    const ParticleSet& p = f.filter->particles();
    s.particle_x_m = p.x_m;
    s.particle_y_m = p.y_m;
    s.particle_yaw_rad = p.yaw_rad;
    s.particle_weight = p.weight;
    if (!f.filter->clusters().empty()) {
      const ParticleCluster& best = f.estimate ? *f.estimate : f.filter->best_cluster();
      s.estimate = best.mean;
      s.estimate_covariance = best.covariance;
      s.hud.max_weight = best.weight;
    }
  }
  if (std::isfinite(f.max_weight)) s.hud.max_weight = f.max_weight;
  if (f.iteration == kLookAroundIteration) s.hud.status = "the filter starts after the turn";
  s.twins = f.twins;
  if (!f.twins.empty()) {
    s.hud.status = std::to_string(f.twins.size()) + (f.twins.size() == 1 ? " twin" : " twins") +
                   " not told apart";
  }
  if (f.sim) {
    s.truth = f.sim->TruePose();
    ScanEndpointsWorld(*f.sim, scan_buffer);
    s.scan_endpoints = *scan_buffer;
  }
  if (s.truth && s.estimate) {
    s.hud.error_m = (s.truth->Position() - s.estimate->Position()).Norm();
    s.hud.error_yaw_rad = NormalizeAngle(s.estimate->yaw_rad - s.truth->yaw_rad);
  }
  return s;
}

// --- TrialRecorder -------------------------------------------------------------------------

TrialRecorder::TrialRecorder(const OccupancyGrid& grid, const LandmarkMap* landmarks,
                             std::string method, const TrialVideoOptions& options)
    : grid_(grid),
      landmarks_(landmarks),
      method_(std::move(method)),
      options_(options),
      renderer_(options.render) {
  if (!options_.snapshot_dir.empty()) EnsureWritableDirectory(options_.snapshot_dir);
  if (options_.snapshot_prefix.empty()) options_.snapshot_prefix = method_;
  video_ = OpenVideo(options_);
}

TrialRecorder::~TrialRecorder() = default;

void TrialRecorder::Record(const TrialFrame& frame) {
  const bool snapshot =
      !options_.snapshot_dir.empty() && Listed(options_.snapshot_iterations, frame.iteration);
  if (!video_ && !snapshot) return;
  const TopDownScene scene = MakeTopDownScene(frame, grid_, landmarks_, method_, &scan_,
                                              frame.camera ? frame.camera : camera_);
  const cv::Mat& image = renderer_.Render(scene);
  if (video_) video_->Write(image);
  if (snapshot) {
    snapshots_.push_back(
        WriteSnapshot(image, options_.snapshot_dir, options_.snapshot_prefix, frame.iteration));
  }
  ++frames_;
}

void TrialRecorder::Close() {
  if (video_) video_->Close();
}

// --- SideBySideRecorder --------------------------------------------------------------------

SideBySideRecorder::SideBySideRecorder(const OccupancyGrid& grid, const LandmarkMap* landmarks,
                                       std::string left_method, std::string right_method,
                                       const TrialVideoOptions& options)
    : grid_(grid),
      landmarks_(landmarks),
      left_method_(std::move(left_method)),
      right_method_(std::move(right_method)),
      options_(options),
      renderer_(HalfPanel(options.render)) {
  if (!options_.snapshot_dir.empty()) EnsureWritableDirectory(options_.snapshot_dir);
  if (options_.snapshot_prefix.empty()) {
    options_.snapshot_prefix = left_method_ + "_vs_" + right_method_;
  }
  video_ = OpenVideo(options_);
}

SideBySideRecorder::~SideBySideRecorder() = default;

void SideBySideRecorder::RecordLeft(const TrialFrame& frame) {
  const TopDownScene scene = MakeTopDownScene(frame, grid_, landmarks_, left_method_, &scan_,
                                              frame.camera ? frame.camera : camera_);
  const cv::Mat& panel = renderer_.Render(scene);
  std::vector<uchar> png;
  cv::imencode(".png", panel, png, {cv::IMWRITE_PNG_COMPRESSION, 1});
  left_panels_.push_back(std::move(png));
  left_iterations_.push_back(frame.iteration);
  panel.copyTo(last_left_);
}

void SideBySideRecorder::Emit(const cv::Mat& left, const cv::Mat& right, int iteration) {
  ComposeSideBySide(left, right, &frame_);
  if (video_) video_->Write(frame_);
  if (!options_.snapshot_dir.empty() && Listed(options_.snapshot_iterations, iteration)) {
    snapshots_.push_back(
        WriteSnapshot(frame_, options_.snapshot_dir, options_.snapshot_prefix, iteration));
  }
  ++frames_;
}

void SideBySideRecorder::RecordRight(const TrialFrame& frame) {
  if (last_left_.empty()) throw std::logic_error("SideBySideRecorder: no left trial recorded");
  const TopDownScene scene = MakeTopDownScene(frame, grid_, landmarks_, right_method_, &scan_,
                                              frame.camera ? frame.camera : camera_);
  renderer_.Render(scene).copyTo(last_right_);
  cv::Mat left = last_left_;
  int iteration = frame.iteration;
  if (next_left_ < left_panels_.size()) {
    left = cv::imdecode(left_panels_[next_left_], cv::IMREAD_COLOR);
    iteration = std::max(iteration, left_iterations_[next_left_]);
    left_panels_[next_left_].clear();
    left_panels_[next_left_].shrink_to_fit();
    ++next_left_;
  }
  Emit(left, last_right_, iteration);
}

void SideBySideRecorder::Close() {
  if (closed_) return;
  closed_ = true;
  if (last_left_.empty()) throw std::logic_error("SideBySideRecorder: no left trial recorded");
  if (last_right_.empty()) {
    // No right trial frame at all: a blank right panel.
    last_right_ = cv::Mat(last_left_.size(), CV_8UC3, cv::Scalar(205, 205, 205));
  }
  for (; next_left_ < left_panels_.size(); ++next_left_) {
    const cv::Mat left = cv::imdecode(left_panels_[next_left_], cv::IMREAD_COLOR);
    Emit(left, last_right_, left_iterations_[next_left_]);
  }
  if (video_) video_->Close();
}

}  // namespace semloc
