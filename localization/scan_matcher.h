// Scan-to-map matching: the pose of the robot's base at which a scan best fits a map, searched
// around a guess (the previous corrected pose composed with the odometry increment).
//
// The map is the set of its obstacle points (MapWindow: the mean of the hits in each occupied
// cell), its likelihood field (Probabilistic Robotics 6.4) M(e) = exp(-d^2 / (2 sigma^2)), 0
// beyond 3 sigma, with d the distance from e to the surface the nearest point lies on: each
// point's local line is fitted to the points within surface_radius_m (point-to-line, as in
// Censi's PL-ICP, 2008), and d is the distance along that line's normal for end points beside
// the point, Euclidean past surface_half_length_m along the line, and Euclidean to the point
// itself where the neighbourhood is not a line (corners, legs). End points in cells the map
// has never observed score only beside a mapped surface or within unobserved_reach_m of the
// mapped points: a new stretch of wall seen at the edge of the range would otherwise be drawn
// to the end of the part already mapped, dragging the pose back along a corridor at every
// scan; an end point that falls between two hits of a far wall, in a cell no beam reached,
// still scores.
//
// (The reach was once 0: an end point in a never-observed cell scored only beside a surface.
// But the range noise puts half the end points of a beam that hits a corner, a leg or a
// surface's end behind it, and the cells right behind an obstacle are the ones no beam
// reaches: those end points scored nothing, the ones in front scored, so every such obstacle
// pushed the scan towards the sensor by a fraction of the noise. Over a room these pushes do
// not cancel: scans with the LDS-01's noise matched from the true pose against a noise-free
// map of the 40-room hotel were off by -3.8e-4 to -4.2e-4 rad at its 40 turning viewpoints
// (4.8e-5 with the reach), the same whether the robot turned either way or stood still; as a sum
// over the matches of the tour, the slow yaw drift of the scan-matched maps. The map's own noise
// still puts its surfaces about 3 mm behind the walls, since the noise spilling into the
// cell in front of a wall is cleared by the next beams and that behind it is not.)
//
// (The field was once the distance to the nearest occupied cell centre, scored only in
// observed cells. Both made the rotation snap: the nearest-point field rises and falls along
// every wall with the spacing of the points, and a scan turned in place against the map of
// the scan before it scores best with its beams on the old beams, a whole beam increment
// (1 degree) away, or with its end points on cell centres; the refinement then sat in one of
// those ripples, 0.005-0.01 rad off, and the next scans agreed with the map so drawn.)
//
// Two stages:
//  1. Correlative search (Olson 2009, "Real-time correlative scan matching", ICRA, section
//     III and IV-B) on the field sampled at cell centres: every rotation in the angular
//     window, stepped so that the farthest end point moves by about half a cell, and every
//     whole-cell translation in the linear window, scored by the mean field at the end points
//     times a Gaussian prior on the departure from the guess (as Cartographer's real-time
//     correlative matcher weighs translation and rotation deltas). Multi-resolution: a
//     low-resolution table holds, at each cell, the maximum of the field over the block of
//     coarse_block_cells x coarse_block_cells cells above and right of it, so a block of
//     translations scored on it is bounded from above; blocks are expanded best first and the
//     search stops when no block can beat the best full-resolution pose found (branch and
//     bound: the result equals that of the exhaustive search).
//  2. Gauss-Newton refinement to a sub-cell pose (Kohlbrecher et al. 2011, "A flexible and
//     scalable SLAM system with full 3D motion estimation", Hector SLAM, section IV-B,
//     Eq. 7-13, here on the exact field: the nearest point is looked up among those nearest
//     to the 3 x 3 cells around e), started at stage 1's pose, with a prior that pulls towards
//     the guess as Cartographer's Ceres scan matcher does: minimise
//        (1 / n) sum_i (1 - M(S_i(xi))) + rho(w_t |t - t_g|^2 + w_r (theta - theta_g)^2)
//     over xi = (t, theta), S_i the end point i at pose xi, (t_g, theta_g) the guess. The
//     data term is the Welsch loss of the surface distances, quadratic in d near the
//     surfaces, minimised by iteratively reweighted least squares (weights M_i / sigma^2).
//     (Hector's (1 - M)^2 is quartic in d at its minimum: so flat there that the weak yaw
//     prior alone held the pose 0.005-0.01 rad towards the guess, the same way at every turn
//     while the odometry's yaw scale is off.) Wheel
//     odometry is good in translation over one step and poor in yaw, so w_t is strong and w_r
//     weak: along a bare corridor, which the scan does not constrain, the pose follows the
//     odometry. rho(q) = c (1 - exp(-q / c)), c = w_t r^2, is the Welsch loss: quadratic
//     within about r of the guess, bounded beyond, so that when the scan puts the pose
//     farther than r from the guess (a wheel slipping on a wall) the odometry does not pull
//     it back; it is minimised by iteratively reweighted Gauss-Newton (the prior weighed by
//     rho'(q) = exp(-q / c) at each step). Steps that do not lower the cost are halved, at
//     most three times.
//
// ScanMatchedMapping ties matcher and OccupancyMapper together, the "scan-matched" poses of
// `semloc map build`: incremental scan-to-map matching (no loop closure), each scan matched
// against the map of all scans before it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "localization/occupancy_mapper.h"
#include "robot/laser_scan.h"
#include "robot/odometry_reading.h"
#include "worlds/geometry.h"
#include "worlds/occupancy_grid.h"

namespace semloc {

struct ScanMatcherParams {
  // Search window around the guess: Cartographer's real-time correlative matcher uses
  // linear_search_window 0.1 m and angular_search_window 20 degrees; wider here so that a
  // drifting wheel odometry between scans of a slow robot never leaves it.
  double linear_window_m = 0.3;
  double angular_window_rad = 0.3;
  // Angular step: half of acos(1 - res^2 / (2 r^2)) for the farthest used end point at r
  // (Olson 2009, section IV-A, steps by one cell there; a whole step left a one-step yaw
  // error that refinement did not always remove), never below this.
  double min_angular_step_rad = 0.005;
  // Block size of the low-resolution table (Olson 2009, section IV-B): 4 cells cut the
  // +-0.3 m window at 5 cm, 13 translations a side, into 4 x 4 blocks.
  int coarse_block_cells = 4;
  // Likelihood field: sigma of the Gaussian, one cell at 5 cm, several times the LDS-01's
  // 0.01 m range noise. Chosen: 0.03 and 0.04 m gave no better maps of the paper world (0.964,
  // 0.966 occupied F1 against 0.983) nor 0.04 m of the hotel (0.776 against 0.780).
  double field_sigma_m = 0.05;
  // A map cell is an obstacle above this occupancy (ROS map_server occupied_thresh).
  double occupied_thresh = 0.65;
  // Beams used: finite returns up to max_range_m, every beam_stride-th.
  double max_range_m = 10.0;
  int beam_stride = 1;
  // Prior on the departure from the guess, multiplying the correlative score: wide (chosen),
  // only there to break the ties of a scan that does not constrain a direction.
  double prior_sigma_translation_m = 0.5;
  double prior_sigma_rotation_rad = 0.5;
  // Gauss-Newton refinement (false: stage 1's pose is the result).
  bool refine = true;
  int gn_max_iterations = 20;  // it converges in 2-12 from stage 1's pose
  // w_t per m^2: Cartographer's 2D translation_weight 10, squared (its residual is
  // weight * delta). Chosen: 10 gave a worse map of the paper world (0.850), 1000 no better
  // (0.980 paper, 0.784 hotel).
  double gn_translation_weight = 100.0;
  // w_r per rad^2: weak (Cartographer uses 40^2), since the yaw is what the scan must fix.
  double gn_rotation_weight = 1.0;
  // r of the prior's Welsch loss: one cell. (Two cells already pull a pose planted 0.18 m
  // from its guess back by 1-3 cm; the maps of the paper world are as good with either.)
  double gn_prior_radius_m = 0.05;
  // The surface model of the field: each obstacle point's local line is fitted to the points
  // within surface_radius_m (three at least); it is a line when the smaller principal
  // variance is at most surface_flatness times the larger. The field of a line point falls
  // off along the normal only, for surface_half_length_m either side of the point (covering
  // the gaps between the points of a wall), and with the Euclidean excess beyond.
  double surface_radius_m = 0.15;
  double surface_half_length_m = 0.075;
  // Chosen: surface_half_length_m 0.05 m and surface_radius_m 0.25 m gave worse maps of the
  // paper world (0.942 and 0.907 occupied F1 against 0.983).
  double surface_flatness = 0.1;
  // How far from a mapped point, or past a surface's end, an end point in a never-observed
  // cell still scores: 2.5 sigma of the LDS-01's 0.01 m range noise (half a 5 cm cell), the
  // noise of the beams that hit the point, not a new surface. (0 pushed every scan towards
  // the sensor, see the header comment. Measured on three tours of a 40-room hotel: 0.025 m
  // gave occupied F1 0.925, 0.831 and 0.929 against 0.618, 0.765 and 0.877; 0.035 m gave 0.908
  // on the first, 0.05 m for the points alone 0.737; another 40-room hotel 0.731 against 0.750, a
  // 30-room one 0.933 against 0.806.)
  double unobserved_reach_m = 0.025;
};

// Throws InputError naming `source` and the field for windows or sigmas that are not finite
// and positive, a block size outside 1..64, a threshold outside (0, 1), a stride < 1,
// negative weights, iterations or reach.
void CheckScanMatcherParams(const ScanMatcherParams& params, const std::string& source);

struct ScanMatchResult {
  Pose2 pose;                      // the matched base pose
  double score = 0.0;              // mean field at the end points from `pose` (0..1)
  Pose2 correlative_pose;          // stage 1's result (whole cells and angular steps)
  double correlative_score = 0.0;  // its score, prior included
  int gn_iterations = 0;
  int beams = 0;  // beams used; 0: nothing to match, pose = guess
};

class ScanMatcher {
 public:
  // `params` must pass CheckScanMatcherParams.
  explicit ScanMatcher(const ScanMatcherParams& params = {});

  // The map: a window of a growing map (OccupancyMapper::ExtractWindow); the field is 0
  // outside it and in cells never observed.
  void SetMap(const MapWindow& map);
  // The map as a grid: the centres of the cells above occupied_thresh as obstacles, the
  // cells other than -1 observed.
  void SetMap(const OccupancyGrid& map);
  // Half the side of the map window a match around a guess can reach: the farthest used
  // range, the linear window, the field's reach and the coarse block (at the resolution of
  // the last map; 0.05 m before any).
  double WindowHalfSizeM(const LaserScan& scan) const;

  // The best pose of the base for `scan` near `guess`.
  ScanMatchResult Match(const LaserScan& scan, const Pose2& guess);
  // Mean field value at the used end points of `scan` from `pose`.
  double Score(const LaserScan& scan, const Pose2& pose);
  // The field at a map point.
  double FieldAt(const Vec2& p) const;

  const ScanMatcherParams& params() const { return params_; }

 private:
  struct Candidate {
    float score;
    int angle;   // index into the angles of this match
    int dx, dy;  // cell offsets (coarse: the block's lower corner)
  };

  void PrepareBeams(const LaserScan& scan);
  float Lookup(const std::vector<float>& table, int x, int y) const {
    return (static_cast<unsigned>(x) < static_cast<unsigned>(width_) &&
            static_cast<unsigned>(y) < static_cast<unsigned>(height_))
               ? table[static_cast<size_t>(y) * static_cast<size_t>(width_) +
                       static_cast<size_t>(x)]
               : 0.0f;
  }
  // The squared surface distance from (wx, wy) to obstacle k, and half its gradient in
  // (hx, hy) when hx is given; infinity where k does not score (see the header comment).
  double SurfaceDistance2(size_t k, double wx, double wy, bool observed, double* hx,
                          double* hy) const;
  // The exact field at a map point and its gradient (per metre) when dfdx is given.
  // `normal`, when given, is set to the surface normal when the distance is along it alone,
  // to (0, 0) when it is Euclidean (a point, or beyond a surface's end).
  double FieldAndGradient(double wx, double wy, double* dfdx, double* dfdy,
                          Vec2* normal = nullptr) const;
  double MeanField(const Pose2& pose) const;
  void Refine(const Pose2& anchor, ScanMatchResult* result) const;

  ScanMatcherParams params_;
  // The window: cells row-major from the bottom row.
  int width_ = 0, height_ = 0;
  double resolution_m_ = 0.05;
  Vec2 origin_;
  std::vector<Vec2> obstacles_;
  std::vector<uint8_t> observed_;
  std::vector<int32_t>
      nearest_;  // per cell: the obstacle point nearest its centre within reach, or -1
  std::vector<int32_t> cell_point_;  // per cell: the obstacle point in it, or -1
  // Per obstacle point: the local surface it lies on.
  struct Surface {
    Vec2 centre;        // the mean of the points within surface_radius_m (a line), or the point
    Vec2 normal;        // unit normal of the line
    bool line = false;  // false: too few neighbours or not flat, matched as a point
  };
  std::vector<Surface> surfaces_;
  std::vector<float> field_;   // per cell: the field at its centre
  std::vector<float> coarse_;  // per cell: the block maximum of field_
  // Per match scratch: end points in the base frame, their cells per rotation, candidates.
  std::vector<Vec2> points_;
  double farthest_m_ = 0.0;
  std::vector<int> cells_;
  std::vector<Candidate> candidates_;
};

struct ScanMatchedMappingParams {
  OccupancyMapperParams mapper;
  ScanMatcherParams matcher;
  // Motion filter: a scan is matched and integrated once the odometry has moved this far
  // since the last integrated scan (Cartographer's motion filter uses 0.2 m and 1 degree;
  // 0.1 m / 0.1 rad keeps every scan of a turning robot while saving a slow robot's
  // near-duplicate scans).
  double min_travel_m = 0.1;
  double min_rotation_rad = 0.1;
  // A match scoring below this keeps the odometry guess (the map there is too thin to trust).
  // Chosen: matches in mapped rooms score 0.85-0.95.
  double min_score = 0.2;
  // false: dead reckoning, every pose from odometry alone (the raw-odometry baseline).
  bool scan_matching = true;
  // Keep every integrated scan (Scans()), for SetPoses after a pose graph optimisation.
  bool keep_scans = false;
};

// Throws InputError naming `source` and the field (and those of the nested structs).
void CheckScanMatchedMappingParams(const ScanMatchedMappingParams& params,
                                   const std::string& source);

// One integrated scan.
struct MappedScan {
  double stamp_s = 0.0;
  Pose2 pose;            // corrected base pose (map frame)
  Pose2 odom_pose;       // the odometry reading it was paired with (odom frame)
  double score = 0.0;    // match score (0 for the first scan and without matching)
  bool matched = false;  // the matcher's pose was taken
};

class ScanMatchedMapping {
 public:
  // `params` must pass CheckScanMatchedMappingParams. `odom_origin` is the pose of the
  // odometry frame's origin in the map frame (a simulation's start pose; identity: the map
  // frame is the odom frame): the first scan is integrated at odom_origin * its odometry pose.
  explicit ScanMatchedMapping(const ScanMatchedMappingParams& params = {},
                              const Pose2& odom_origin = {});

  // One (odometry, scan) pair, in time order: the odometry reading taken with the scan.
  // Returns true when the scan passed the motion filter and was integrated.
  bool AddScan(const OdometryReading& odometry, const LaserScan& scan);

  // The corrected base pose at the latest odometry reading: the last integrated pose
  // composed with the odometry increment since.
  Pose2 CurrentPose() const;
  const std::vector<MappedScan>& Trajectory() const { return trajectory_; }
  // The integrated scans, one per trajectory entry (empty unless keep_scans).
  const std::vector<LaserScan>& Scans() const { return scans_; }
  // Replaces the integrated scans' poses (one per trajectory entry, e.g. optimised by a pose
  // graph) and rebuilds the map from the kept scans at them; later scans continue from the
  // last one. Requires keep_scans (std::logic_error otherwise, or for a size mismatch).
  void SetPoses(const std::vector<Pose2>& poses);
  const OccupancyMapper& mapper() const { return mapper_; }
  // Wall time spent matching (building the field included) and integrating, seconds.
  double MatchSeconds() const { return match_s_; }
  double IntegrateSeconds() const { return integrate_s_; }

 private:
  ScanMatchedMappingParams params_;
  OccupancyMapper mapper_;
  ScanMatcher matcher_;
  Pose2 odom_origin_;
  bool started_ = false;
  Pose2 last_pose_;    // corrected pose of the last integrated scan
  Pose2 last_odom_;    // its odometry pose
  Pose2 latest_odom_;  // the latest odometry pose seen
  std::vector<MappedScan> trajectory_;
  std::vector<LaserScan> scans_;
  MapWindow window_;  // scratch: the map around the guess
  double match_s_ = 0.0, integrate_s_ = 0.0;
};

// The pose increment a -> b expressed in a's frame: a^-1 * b.
Pose2 RelativePose(const Pose2& a, const Pose2& b);

}  // namespace semloc
