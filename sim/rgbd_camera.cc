#include "sim/rgbd_camera.h"

#include <cmath>
#include <sstream>

#include "sim/normal_table.h"
#include "worlds/input_error.h"
#include "worlds/yaml_reader.h"

namespace semloc {

namespace {

template <typename T>
std::string Got(const T& v) {
  std::ostringstream s;
  s << "got " << v;
  return s.str();
}

std::vector<ObjectClass> ClassesOf(const World& world) {
  std::vector<ObjectClass> classes;
  classes.reserve(world.objects.size());
  for (const WorldObject& o : world.objects) classes.push_back(o.cls);
  return classes;
}

}  // namespace

CameraIntrinsics D435Intrinsics(int width, int height) {
  CameraIntrinsics k;
  k.fx = 615.0 * width / 640.0;
  k.fy = 615.0 * height / 480.0;
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  k.width = width;
  k.height = height;
  return k;
}

CameraIntrinsics WaffleGazeboIntrinsics(int width, int height) {
  constexpr double kHorizontalFovRad = 1.3439;
  CameraIntrinsics k;
  k.fx = 0.5 * width / std::tan(0.5 * kHorizontalFovRad);
  k.fy = k.fx;
  k.cx = 0.5 * width;
  k.cy = 0.5 * height;
  k.width = width;
  k.height = height;
  return k;
}

const std::vector<std::string>& CameraPresetNames() {
  static const std::vector<std::string> names = {"d435_640x480", "d435_320x240",
                                                 "waffle_gazebo_640x360", "waffle_gazebo_320x180"};
  return names;
}

std::string CameraPresetList() {
  std::string list;
  for (const std::string& n : CameraPresetNames()) list += (list.empty() ? "" : ", ") + n;
  return list;
}

CameraIntrinsics CameraPreset(const std::string& name) {
  if (name == "d435_640x480") return D435Intrinsics(640, 480);
  if (name == "d435_320x240") return D435Intrinsics(320, 240);
  if (name == "waffle_gazebo_640x360") return WaffleGazeboIntrinsics(640, 360);
  if (name == "waffle_gazebo_320x180") return WaffleGazeboIntrinsics(320, 180);
  throw InputError("camera", 0, "preset",
                   "unknown preset '" + name + "' (one of " + CameraPresetList() + ")");
}

void ApplyCameraPreset(const std::string& name, RgbdCameraParams* params) {
  params->intrinsics = CameraPreset(name);
  const RgbdCameraParams d435;
  const bool gazebo = name.rfind("waffle_gazebo_", 0) == 0;
  params->min_depth_m = gazebo ? 0.4 : d435.min_depth_m;
  params->max_depth_m = gazebo ? 5.0 : d435.max_depth_m;
  params->depth_noise = gazebo ? false : d435.depth_noise;
}

RgbdCameraParams RgbdCameraParamsFor(const RobotDescription& robot) {
  RgbdCameraParams p;
  p.mount = robot.camera_mount;
  p.height_m = robot.camera_height_m;
  return p;
}

void CheckRgbdCameraParams(const RgbdCameraParams& p, const std::string& source) {
  auto require = [&](bool ok, const char* field, const std::string& what) {
    if (!ok) throw InputError(source, 0, field, what);
  };
  const CameraIntrinsics& k = p.intrinsics;
  require(k.width >= 1 && k.width <= 4096, "width", "must be in 1..4096, " + Got(k.width));
  require(k.height >= 1 && k.height <= 4096, "height", "must be in 1..4096, " + Got(k.height));
  require(std::isfinite(k.fx) && k.fx > 0, "fx", "must be > 0, " + Got(k.fx));
  require(std::isfinite(k.fy) && k.fy > 0, "fy", "must be > 0, " + Got(k.fy));
  require(std::isfinite(k.cx) && k.cx >= 0 && k.cx <= k.width, "cx",
          "must lie on the image (0.." + std::to_string(k.width) + "), " + Got(k.cx));
  require(std::isfinite(k.cy) && k.cy >= 0 && k.cy <= k.height, "cy",
          "must lie on the image (0.." + std::to_string(k.height) + "), " + Got(k.cy));
  require(std::isfinite(p.mount.x) && std::isfinite(p.mount.y) && std::isfinite(p.mount.yaw_rad),
          "mount", "must be finite");
  require(std::isfinite(p.height_m) && p.height_m >= 0 && p.height_m <= 10, "height_m",
          "must be in 0..10 m, " + Got(p.height_m));
  require(std::isfinite(p.min_depth_m) && p.min_depth_m > 0, "min_depth_m",
          "must be > 0, " + Got(p.min_depth_m));
  require(std::isfinite(p.max_depth_m) && p.max_depth_m > p.min_depth_m && p.max_depth_m <= 20,
          "max_depth_m",
          "must be greater than min_depth_m and at most 20 m, " + Got(p.max_depth_m));
  require(std::isfinite(p.depth_noise_k_per_m) && p.depth_noise_k_per_m >= 0, "depth_noise_k_per_m",
          "must be >= 0, " + Got(p.depth_noise_k_per_m));
  require(std::isfinite(p.rate_hz) && p.rate_hz > 0 && p.rate_hz <= 1000, "rate_hz",
          "must be in (0, 1000], " + Got(p.rate_hz));
  CheckSegmentationParams(p.segmentation, source);
}

RgbdCameraParams ParseRgbdCameraParams(const YamlField& f, RgbdCameraParams d) {
  f.CheckKeys({"preset", "width", "height", "fx", "fy", "cx", "cy", "mount", "height_m",
               "min_depth_m", "max_depth_m", "depth_noise", "depth_noise_k_per_m", "rate_hz",
               "segmentation"});
  if (const auto preset = f.Optional("preset")) {
    const std::string name = preset->AsString();
    bool known = false;
    for (const std::string& n : CameraPresetNames()) known = known || n == name;
    if (!known) preset->Fail("unknown preset '" + name + "' (one of " + CameraPresetList() + ")");
    ApplyCameraPreset(name, &d);
  }
  CameraIntrinsics& k = d.intrinsics;
  k.width = static_cast<int>(f.GetInt("width", k.width));
  k.height = static_cast<int>(f.GetInt("height", k.height));
  k.fx = f.GetDouble("fx", k.fx);
  k.fy = f.GetDouble("fy", k.fy);
  k.cx = f.GetDouble("cx", k.cx);
  k.cy = f.GetDouble("cy", k.cy);
  if (const auto m = f.Optional("mount")) {
    const auto v = m->AsDoubles(3);
    d.mount = {v[0], v[1], v[2]};
  }
  d.height_m = f.GetDouble("height_m", d.height_m);
  d.min_depth_m = f.GetDouble("min_depth_m", d.min_depth_m);
  d.max_depth_m = f.GetDouble("max_depth_m", d.max_depth_m);
  d.depth_noise = f.GetBool("depth_noise", d.depth_noise);
  d.depth_noise_k_per_m = f.GetDouble("depth_noise_k_per_m", d.depth_noise_k_per_m);
  d.rate_hz = f.GetDouble("rate_hz", d.rate_hz);
  if (const auto s = f.Optional("segmentation")) {
    d.segmentation = ParseSegmentationParams(*s, d.segmentation);
  }
  CheckRgbdCameraParams(d, f.file() + ":" + std::to_string(f.line()) + ": " + f.path());
  return d;
}

RgbdCamera::RgbdCamera(const World& world, const RgbdCameraParams& params,
                       const CameraRenderParams& render, const EglContextOptions& egl)
    : params_(params),
      renderer_(world, params.intrinsics, render, egl),
      segmentation_(params.segmentation, ClassesOf(world)) {}

void RgbdCamera::Capture(const PhysicsWorld& physics, double stamp_s, Rng& rng, RgbdFrame* frame) {
  for (size_t i = 0; i < physics.PeopleCount(); ++i) {
    renderer_.SetDynamicPose(physics.PersonObjectIndex(i), physics.PersonPose(i));
  }
  const Pose2 camera = physics.RobotPose().Compose(params_.mount);
  renderer_.Render(camera, params_.height_m);
  Measure(stamp_s, rng, frame);
}

void RgbdCamera::CaptureAt(const Pose2& robot_pose, double stamp_s, Rng& rng, RgbdFrame* frame) {
  renderer_.Render(robot_pose.Compose(params_.mount), params_.height_m);
  Measure(stamp_s, rng, frame);
}

void RgbdCamera::Measure(double stamp_s, Rng& rng, RgbdFrame* frame) {
  const CameraIntrinsics& k = params_.intrinsics;
  const size_t pixels = static_cast<size_t>(k.width) * k.height;
  frame->stamp_s = stamp_s;
  frame->intrinsics = k;
  frame->mount = params_.mount;
  frame->height_m = params_.height_m;
  frame->min_depth_m = params_.min_depth_m;
  frame->max_depth_m = params_.max_depth_m;
  frame->rgb.assign(renderer_.rgb().begin(), renderer_.rgb().end());

  segmentation_.Segment(k.width, k.height, renderer_.instance_ids().data(),
                        renderer_.depth_m().data(), rng, &frame->instance_ids, &frame->detections);

  // Depth: Z + N(0, (k z^2)^2), in millimetres, 0 outside the range. Four normals per draw.
  frame->depth_mm.resize(pixels);
  const float* z = renderer_.depth_m().data();
  uint16_t* out = frame->depth_mm.data();
  const float k_noise = params_.depth_noise ? static_cast<float>(params_.depth_noise_k_per_m) : 0;
  const float z_min = static_cast<float>(params_.min_depth_m);
  const float z_max = static_cast<float>(params_.max_depth_m);
  const NormalTable& normal = NormalTable::Get();
  float n[4] = {0, 0, 0, 0};
  for (size_t i = 0; i < pixels; ++i) {
    if (k_noise > 0 && (i & 3) == 0) normal.FromBits(rng.Bits(), n);
    const float zi = z[i];
    const float measured = zi + k_noise * zi * zi * n[i & 3];
    out[i] = zi > 0 && measured >= z_min && measured <= z_max
                 ? static_cast<uint16_t>(measured * 1000.0f + 0.5f)  // positive: rounds
                 : 0;
  }
}

bool RgbdCamera::Update(const PhysicsWorld& physics, double time_s, Rng& rng) {
  // Half a microsecond of slack, as the lidar's: times summed from 0.01 s steps drift a hair.
  constexpr double kSlackS = 5e-7;
  if (captured_ && time_s < next_frame_s_ - kSlackS) return false;
  Capture(physics, time_s, rng, &last_frame_);
  // Keep the nominal cadence; after a gap longer than a period, restart it from now.
  next_frame_s_ = captured_ ? next_frame_s_ + PeriodS() : time_s + PeriodS();
  captured_ = true;
  if (next_frame_s_ <= time_s - kSlackS) next_frame_s_ = time_s + PeriodS();
  return true;
}

}  // namespace semloc
