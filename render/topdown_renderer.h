// The top view of a localization run, one video frame at a time, as in the paper's figures
// 10-12: the occupancy grid, the semantic landmarks, the particles coloured by weight with a
// heading tick each, the true robot in a light red box, the estimate with its 2-sigma
// covariance ellipse, the lidar endpoints, an inset of the camera view with its instance masks
// and labels, and a HUD (method, iteration, particle count, Max_weight, error, time).
//
// The map layers (grid texture, landmark fills, scan endpoints) are drawn off-screen with
// OpenGL ES through EGL (egl_context.h) into a framebuffer object and read back; the particles
// (tens of thousands: dot and heading tick each) are splatted into the read-back image by a
// plain loop, which on llvmpipe is 30x cheaper than GL points and lines (see the .cc); the few
// thick or anti-aliased shapes (outlines, robot, ellipse) and all text are drawn with OpenCV.
//
// The input is a plain TopDownScene of views into the caller's arrays, so render/ knows
// nothing of the simulator (sim/trial_video.h fills one from a trial).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "localization/landmark_map.h"
#include "render/egl_context.h"
#include "render/gl_program.h"
#include "robot/rgbd_frame.h"
#include "worlds/geometry.h"
#include "worlds/object_class.h"
#include "worlds/occupancy_grid.h"

namespace semloc {

// What the HUD prints. NaN errors print as "-" (no ground truth).
struct TopDownHud {
  std::string method;  // "amcl", "semantic+"
  int iteration = 0;   // filter updates so far; negative: before the filter starts (a look-around)
  double sim_time_s = 0.0;
  double max_weight = 0.0;  // the paper's Max_weight
  double error_m = std::numeric_limits<double>::quiet_NaN();
  double error_yaw_rad = std::numeric_limits<double>::quiet_NaN();
  std::string status;  // free text under the numbers ("converged at 23"), may be empty
};

struct TopDownScene {
  const OccupancyGrid* grid = nullptr;     // required; sets the view (FitTopDownView)
  const LandmarkMap* landmarks = nullptr;  // optional
  // The particles, structure of arrays as in ParticleSet (equal lengths; weights need not sum
  // to 1: they are normalized here).
  std::span<const float> particle_x_m, particle_y_m, particle_yaw_rad, particle_weight;
  std::optional<Pose2> truth;
  std::optional<Pose2> estimate;
  Eigen::Matrix3d estimate_covariance = Eigen::Matrix3d::Zero();  // (x, y, yaw)
  // Places the estimate cannot yet be told from (semantic+'s twins): a ring and an arrow.
  std::vector<Pose2> twins;
  std::span<const Vec2> scan_endpoints;  // world frame
  const RgbdFrame* camera = nullptr;     // optional inset (rgb, instance_ids, detections)
  TopDownHud hud;
};

// World (x right, y up, metres) to image (column right, row down, pixels). Pixel (c, r) covers
// [c, c+1) x [r, r+1): a point maps to the pixel floor(ToPixel(p)).
struct TopDownView {
  double ppm = 10.0;     // pixels per metre
  double min_x_m = 0.0;  // world x at image column offset_x_px
  double max_y_m = 0.0;  // world y at image row offset_y_px
  double offset_x_px = 0.0;
  double offset_y_px = 0.0;
  cv::Point2d ToPixel(const Vec2& p) const {
    return {offset_x_px + (p.x - min_x_m) * ppm, offset_y_px + (max_y_m - p.y) * ppm};
  }
};

// The largest scale that fits the whole grid into a width x height panel with margin_px on
// every side, centred. When the map, at that scale, also fits between a left column of
// left_reserve_px and a right one of right_reserve_px (the HUD's and the camera inset's), it
// is centred between them instead, so that neither covers it; when it does not, it moves left
// (not past the margin) to clear the right column.
TopDownView FitTopDownView(const OccupancyGrid& grid, int width, int height, int margin_px,
                           int left_reserve_px = 0, int right_reserve_px = 0);

struct TopDownStyle {
  // Particles: colour by w * N (the weight relative to uniform) on a log scale, from
  // weight_cold at or below 1/weight_range x uniform, through weight_uniform at exactly
  // uniform (all particles after a resampling), to weight_hot at or above weight_range x.
  Rgb weight_cold{0, 200, 255};
  Rgb weight_uniform{40, 60, 255};
  Rgb weight_hot{255, 0, 0};
  double weight_range = 30.0;
  // Each particle: a square dot particle_px wide centred on its pixel and a heading tick
  // heading_tick_px long.
  float particle_px = 3.0f;
  float heading_tick_px = 7.0f;
  // Landmark footprints: class colour blended over the map with this opacity.
  float landmark_fill_alpha = 0.55f;
  bool landmark_labels = true;
  Rgb scan{230, 0, 230};
  float scan_px = 3.0f;
  Rgb truth{0, 140, 0};
  Rgb truth_box{255, 110, 110};  // the paper's "light red rectangular box"
  double truth_box_m = 1.2;      // side of the box
  double robot_radius_m = 0.22;
  Rgb estimate{0, 0, 0};
  double ellipse_sigma = 2.0;       // ellipse at this many standard deviations
  double inset_width_share = 0.28;  // camera inset width / panel width
  double hud_column_share = 0.25;   // the HUD's column (kept free of the map when it can be)
  float mask_alpha = 0.45f;         // instance-mask tint over the camera image
};

struct TopDownRenderParams {
  int width = 1280;  // panel size in pixels (even, for yuv420p video)
  int height = 720;
  int margin_px = 12;
  TopDownStyle style;
};

// Throws std::invalid_argument for sizes that are not even or outside 16..8192.
void CheckTopDownRender(const TopDownRenderParams& params);

// The colour of a particle of weight `weight` in a set of `count` whose weights sum to
// `weight_sum` (see TopDownStyle).
Rgb ParticleWeightColor(const TopDownStyle& style, double weight, double weight_sum, size_t count);

class TopDownRenderer {
 public:
  // Creates its own EGL context. Throws EglError when none can be made, std::invalid_argument
  // for bad parameters, std::runtime_error for GL failures.
  explicit TopDownRenderer(const TopDownRenderParams& params = {},
                           const EglContextOptions& egl = {});
  ~TopDownRenderer();
  TopDownRenderer(const TopDownRenderer&) = delete;
  TopDownRenderer& operator=(const TopDownRenderer&) = delete;

  // Renders `scene` into `out` (8-bit BGR, width x height; may be a region of a larger image,
  // e.g. one half of a side-by-side frame). std::invalid_argument without a grid or for a
  // wrong-sized `out` or particle arrays of unequal length.
  void Render(const TopDownScene& scene, cv::Mat out);
  // The same into an image of its own, reused from call to call.
  const cv::Mat& Render(const TopDownScene& scene);

  // The view of every frame of `grid` (the HUD column is hud_column_share of the width, the
  // inset's column inset_width_share of it plus a gap).
  TopDownView View(const OccupancyGrid& grid) const;
  const TopDownRenderParams& params() const { return params_; }
  const EglContext& egl() const { return egl_; }

 private:
  void UploadGrid(const OccupancyGrid& grid);
  void DrawGl(const TopDownScene& scene, const TopDownView& view);
  void DrawOverlay(const TopDownScene& scene, const TopDownView& view, cv::Mat& out) const;

  TopDownRenderParams params_;
  EglContext egl_;
  GlProgram grid_program_, shape_program_;
  int u_grid_xform_ = -1, u_grid_tex_ = -1, u_shape_xform_ = -1, u_point_px_ = -1;
  unsigned fbo_ = 0, rb_color_ = 0, grid_tex_ = 0, vbo_ = 0, vao_ = 0;
  // The grid in the texture: identified by address, size and a checksum of its cells.
  const OccupancyGrid* grid_key_ = nullptr;
  int grid_w_ = 0, grid_h_ = 0;
  uint64_t grid_hash_ = 0;
  std::vector<float> vertices_;  // x, y (world), r, g, b, a per vertex; reused
  std::vector<uint32_t> order_;  // particles, cold to hot; reused
  std::vector<uint32_t> bucket_start_;
  std::vector<uint8_t> bucket_of_;
  std::vector<uint8_t> rgba_;  // read-back; reused
  cv::Mat frame_;
};

// Two scenes side by side in one width x height frame (e.g. amcl | semantic+): `renderer`'s
// panels must be width/2 x height. A thin dark line separates them.
void RenderSideBySide(TopDownRenderer& renderer, const TopDownScene& left,
                      const TopDownScene& right, cv::Mat* frame);
// Two rendered panels (same size) side by side into `frame`.
void ComposeSideBySide(const cv::Mat& left, const cv::Mat& right, cv::Mat* frame);

}  // namespace semloc
