// The RGB-D camera: an Intel RealSense D435 on the robot, with an instance segmentation
// network behind it (segmentation_model.h). It owns its parameters, its noise models and its
// output frame (MVSim-style sensor lifecycle: Update() after each physics step takes a frame
// when one is due).
//
// One frame: the world rendered from the camera's true pose (render/camera_renderer.h; people
// where the physics has them now), then
//   depth      Z along the optical axis plus zero-mean Gaussian noise of sigma_z = k z^2 (stereo
//              depth error grows with the square of range), rounded to millimetres; readings
//              outside [min_depth_m, max_depth_m] become 0 (no depth);
//   colour     the rendered RGB, as is;
//   instances  the segmentation model's masks and detections from the true ids and depth.
// Draws from the Rng in a fixed order: segmentation first, then depth noise row by row.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "render/camera_renderer.h"
#include "render/egl_context.h"
#include "robot/rgbd_frame.h"
#include "robot/robot_description.h"
#include "sim/physics_world.h"
#include "sim/segmentation_model.h"
#include "worlds/random.h"
#include "worlds/world.h"

namespace semloc {

class YamlField;

// The D435's colour stream intrinsics scaled to width x height from its 640x480 calibration
// (fx = fy = 615, the principal point at the image centre; rgbd_frame.h).
CameraIntrinsics D435Intrinsics(int width, int height);
// The paper's robot as simulated in its experiments: the TurtleBot3 Waffle's Gazebo depth
// sensor (ROBOTIS turtlebot3_description, turtlebot3_waffle.gazebo.xacro, "realsense_R200"):
// horizontal_fov 1.3439 rad at 1920x1080, scaled to width x height (fx = fy = width / (2 tan
// (1.3439 / 2)), the principal point at the image centre).
CameraIntrinsics WaffleGazeboIntrinsics(int width, int height);
// Named presets: "d435_640x480" (the default) and "d435_320x240" (half resolution, for speed);
// "waffle_gazebo_640x360" and "waffle_gazebo_320x180", the paper's simulated sensor.
const std::vector<std::string>& CameraPresetNames();
// The names joined by ", " (for messages and --help).
std::string CameraPresetList();
// The preset's intrinsics. Throws InputError (field "preset") for an unknown name.
CameraIntrinsics CameraPreset(const std::string& name);

struct RgbdCameraParams {
  CameraIntrinsics intrinsics = D435Intrinsics(640, 480);
  // Mount in the robot's base frame and height above the floor (RobotDescription's
  // camera_mount and camera_height_m: the Waffle's URDF camera_link).
  Pose2 mount{0.064, -0.065, 0.0};
  double height_m = 0.3;
  // Depth range: the D435 measures from 0.3 m (its minimum depth at 640x480) and is used to
  // 4 m indoors (the datasheet's ideal range is 0.3..3 m).
  double min_depth_m = 0.3;
  double max_depth_m = 4.0;
  // sigma_z = depth_noise_k_per_m * z^2. 0.01 /m: the D435 datasheet's depth RMS error of at
  // most 2 % at 2 m (sigma 4 cm at 2 m, 1 cm at 1 m, 16 cm at 4 m).
  bool depth_noise = true;
  double depth_noise_k_per_m = 0.01;
  // Frames per second: 15 Hz, a D435 RGB-D mode; the mapper uses fewer.
  double rate_hz = 15.0;
  SegmentationParams segmentation;
};

// Sets the preset's whole sensor model in `params`: intrinsics, depth range and depth noise.
// d435_*: 0.3..4 m with the D435's noise (RgbdCameraParams' defaults). waffle_gazebo_*:
// 0.4..5 m without noise, as the paper's Gazebo sensor gives it: the gazebo_ros_openni_kinect
// plugin blanks depth below pointCloudCutoff (0.4 m in the Waffle's xacro) and beyond
// pointCloudCutoffMax (its default, 5 m, the xacro sets none), and Gazebo applies no noise to
// depth sensors. Mount, height, rate and segmentation are left as they are. Throws as
// CameraPreset.
void ApplyCameraPreset(const std::string& name, RgbdCameraParams* params);
// The defaults above with the mount and height of `robot`.
RgbdCameraParams RgbdCameraParamsFor(const RobotDescription& robot);
// Throws InputError naming `source` and the field: image size outside 1..4096, non-positive
// focal lengths, a principal point off the image, a non-finite mount, height outside 0..10 m,
// depth range not 0 < min < max <= 20 m, negative noise, a non-positive rate, and every check
// of CheckSegmentationParams.
void CheckRgbdCameraParams(const RgbdCameraParams& params, const std::string& source);
// Reads a scenario's `camera:` block: preset (a name of CameraPresetNames; sets the
// intrinsics), width, height, fx, fy, cx, cy (override the preset), mount [x, y, yaw],
// height_m, min_depth_m, max_depth_m, depth_noise, depth_noise_k_per_m, rate_hz and a nested
// `segmentation:` block. Unknown keys are errors; missing keys keep `defaults`.
RgbdCameraParams ParseRgbdCameraParams(const YamlField& f, RgbdCameraParams defaults = {});

class RgbdCamera {
 public:
  // Builds the renderer for `world` (an EGL context of its own; throws EglError when none can
  // be made). `params` must pass CheckRgbdCameraParams.
  RgbdCamera(const World& world, const RgbdCameraParams& params,
             const CameraRenderParams& render = {}, const EglContextOptions& egl = {});

  const RgbdCameraParams& params() const { return params_; }
  double PeriodS() const { return 1.0 / params_.rate_hz; }
  std::string_view EglPlatformName() const { return renderer_.egl().PlatformName(); }
  const CameraRenderer& renderer() const { return renderer_; }

  // One frame from the robot's true pose in `physics`, people where it has them now.
  void Capture(const PhysicsWorld& physics, double stamp_s, Rng& rng, RgbdFrame* frame);
  // One frame with the robot's base at `robot_pose`; dynamic objects where SetDynamicPose last
  // put them (their World pose until then).
  void CaptureAt(const Pose2& robot_pose, double stamp_s, Rng& rng, RgbdFrame* frame);
  void SetDynamicPose(int object_index, const Pose2& pose) {
    renderer_.SetDynamicPose(object_index, pose);
  }

  // Sensor lifecycle: call after every physics step with the world's time. Takes a frame when
  // one is due (the first at the first call, then every PeriodS()) and returns true; the frame
  // stays in LastFrame() until the next.
  bool Update(const PhysicsWorld& physics, double time_s, Rng& rng);
  const RgbdFrame& LastFrame() const { return last_frame_; }

  // Truth behind the last frame, for evaluation and tests: per pixel the object index + 1 (0:
  // walls, floor, ceiling, nothing) and the exact Z in metres (0: nothing within the far clip),
  // and the instances the segmentation model saw.
  const std::vector<uint32_t>& TruthInstanceIds() const { return renderer_.instance_ids(); }
  const std::vector<float>& TrueDepthM() const { return renderer_.depth_m(); }
  const std::vector<InstanceStats>& VisibleInstances() const {
    return segmentation_.LastInstances();
  }
  const SegmentationModel& segmentation() const { return segmentation_; }

 private:
  void Measure(double stamp_s, Rng& rng, RgbdFrame* frame);

  RgbdCameraParams params_;
  CameraRenderer renderer_;
  SegmentationModel segmentation_;
  RgbdFrame last_frame_;
  bool captured_ = false;  // false until the first Update()
  double next_frame_s_ = 0.0;
};

}  // namespace semloc
