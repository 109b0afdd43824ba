// The top-down renderer (render/topdown_renderer.h), the MP4 / snapshot writers
// (render/video_writer.h) and the trial recorder (sim/trial_video.h).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "localization/amcl_map.h"
#include "render/topdown_renderer.h"
#include "render/video_writer.h"
#include "sim/lidar.h"
#include "sim/localization_trial.h"
#include "sim/trial_video.h"
#include "test_util.h"
#include "worlds/generator.h"
#include "worlds/input_error.h"
#include "worlds/rasterize.h"

namespace semloc {
namespace {

using semloc::testing::TempDir;

// 10 m x 5 m of free cells with its lower-left corner at (-2, 1).
OccupancyGrid FreeGrid() { return OccupancyGrid(200, 100, 0.05, {-2.0, 1.0, 0.0}, kCellFree); }

// The world point whose pixel is (col, row), at the pixel's centre.
Vec2 PixelCentreToWorld(const TopDownView& v, int col, int row) {
  return {v.min_x_m + (col + 0.5 - v.offset_x_px) / v.ppm,
          v.max_y_m - (row + 0.5 - v.offset_y_px) / v.ppm};
}

cv::Vec3b Bgr(const Rgb& c) { return {c.b, c.g, c.r}; }

void ExpectNear(const cv::Vec3b& got, const cv::Vec3b& want, int tol, const std::string& what) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(got[k], want[k], tol)
        << what << ": got BGR(" << int(got[0]) << "," << int(got[1]) << "," << int(got[2])
        << ") want (" << int(want[0]) << "," << int(want[1]) << "," << int(want[2]) << ")";
  }
}

TEST(TopDownView, FitsTheGridCentredWithTheLargestScale) {
  // 640 x 360 with a 20 px margin leaves 600 x 320: 60 px/m across 10 m, 64 px/m across 5 m.
  const TopDownView v = FitTopDownView(FreeGrid(), 640, 360, 20);
  EXPECT_DOUBLE_EQ(v.ppm, 60.0);
  EXPECT_DOUBLE_EQ(v.offset_x_px, 20.0);  // (640 - 600) / 2
  EXPECT_DOUBLE_EQ(v.offset_y_px, 30.0);  // (360 - 300) / 2
  const cv::Point2d top_left = v.ToPixel({-2.0, 6.0});
  EXPECT_DOUBLE_EQ(top_left.x, 20.0);
  EXPECT_DOUBLE_EQ(top_left.y, 30.0);
  const cv::Point2d p = v.ToPixel({3.0, 3.5});
  EXPECT_DOUBLE_EQ(p.x, 20.0 + 5.0 * 60.0);
  EXPECT_DOUBLE_EQ(p.y, 30.0 + 2.5 * 60.0);
}

TEST(TopDownRenderer, RejectsOddSizesAndBadScenes) {
  TopDownRenderParams odd;
  odd.width = 641;
  EXPECT_THROW(CheckTopDownRender(odd), std::invalid_argument);
  TopDownRenderParams p;
  p.width = 64;
  p.height = 48;
  TopDownRenderer r(p);
  EXPECT_THROW(r.Render(TopDownScene{}), std::invalid_argument);  // no grid
  const OccupancyGrid g = FreeGrid();
  TopDownScene s;
  s.grid = &g;
  const std::vector<float> two = {0.f, 1.f}, one = {0.f};
  s.particle_x_m = two;
  s.particle_y_m = one;
  s.particle_yaw_rad = two;
  s.particle_weight = two;
  EXPECT_THROW(r.Render(s), std::invalid_argument);
}

TEST(TopDownRenderer, ParticleAndLandmarkPixelsHaveTheirColours) {
  TopDownRenderParams params;
  params.width = 640;
  params.height = 360;
  params.margin_px = 20;
  params.style.landmark_labels = false;
  TopDownRenderer renderer(params);
  const OccupancyGrid grid = FreeGrid();
  const TopDownView v = renderer.View(grid);
  ASSERT_DOUBLE_EQ(v.ppm, 60.0);

  // 100 particles: one holds all the weight (hot), the others none (cold). They sit right of
  // the HUD and above the scale bar, headings pointing down so ticks miss the probed pixels.
  const int hot_col = 500, hot_row = 100, cold_col = 450, cold_row = 150;
  const Vec2 hot = PixelCentreToWorld(v, hot_col, hot_row);
  const Vec2 cold = PixelCentreToWorld(v, cold_col, cold_row);
  std::vector<float> x(100), y(100), yaw(100, static_cast<float>(-M_PI / 2)), w(100, 0.0f);
  for (int i = 0; i < 100; ++i) {
    x[i] = static_cast<float>(cold.x);
    y[i] = static_cast<float>(cold.y);
  }
  x[37] = static_cast<float>(hot.x);
  y[37] = static_cast<float>(hot.y);
  w[37] = 1.0f;

  // A table well inside the free space, away from the particles.
  LandmarkMap landmarks;
  Landmark table;
  table.id = 0;
  table.cls = ObjectClass::kTable;
  table.centroid = PixelCentreToWorld(v, 300, 250);
  table.length_m = 1.0;
  table.width_m = 0.6;
  landmarks.Add(table);

  TopDownScene s;
  s.grid = &grid;
  s.landmarks = &landmarks;
  s.particle_x_m = x;
  s.particle_y_m = y;
  s.particle_yaw_rad = yaw;
  s.particle_weight = w;
  const cv::Mat& img = renderer.Render(s);
  ASSERT_EQ(img.cols, 640);
  ASSERT_EQ(img.rows, 360);

  // w N = 100 is beyond the hot end of the scale; 0 is the cold end.
  EXPECT_EQ(ParticleWeightColor(params.style, 1.0, 1.0, 100), params.style.weight_hot);
  EXPECT_EQ(ParticleWeightColor(params.style, 0.0, 1.0, 100), params.style.weight_cold);
  EXPECT_EQ(ParticleWeightColor(params.style, 0.01, 1.0, 100), params.style.weight_uniform);
  ExpectNear(img.at<cv::Vec3b>(hot_row, hot_col), Bgr(params.style.weight_hot), 0, "hot particle");
  ExpectNear(img.at<cv::Vec3b>(cold_row, cold_col), Bgr(params.style.weight_cold), 0,
             "cold particle");

  // The footprint: the class colour over the white free space at the fill opacity.
  const Rgb c = ObjectClassColor(ObjectClass::kTable);
  const float a = params.style.landmark_fill_alpha;
  auto blend = [a](uint8_t v) { return static_cast<uint8_t>(std::lround(a * v + (1 - a) * 255)); };
  ExpectNear(img.at<cv::Vec3b>(250 + 4, 300 - 6), {blend(c.b), blend(c.g), blend(c.r)}, 2,
             "table footprint");
  // Free space is white, the frame outside the grid unknown grey.
  ExpectNear(img.at<cv::Vec3b>(300, 550), {255, 255, 255}, 0, "free cell");
  ExpectNear(img.at<cv::Vec3b>(10, 630), {205, 205, 205}, 0, "outside the grid");
}

TEST(TopDownRenderer, SideBySideKeepsBothPanels) {
  TopDownRenderParams params;
  params.width = 320;
  params.height = 180;
  TopDownRenderer renderer(params);
  const OccupancyGrid grid = FreeGrid();
  TopDownScene left, right;
  left.grid = right.grid = &grid;
  left.hud.method = "amcl";
  right.hud.method = "semantic+";
  right.truth = Pose2{3.0, 3.5, 0.0};
  cv::Mat frame;
  RenderSideBySide(renderer, left, right, &frame);
  ASSERT_EQ(frame.cols, 640);
  ASSERT_EQ(frame.rows, 180);
  const cv::Mat l = renderer.Render(left).clone();
  const cv::Mat r = renderer.Render(right).clone();
  EXPECT_EQ(cv::norm(frame(cv::Rect(0, 0, 318, 180)), l(cv::Rect(0, 0, 318, 180)), cv::NORM_INF),
            0);
  EXPECT_EQ(cv::norm(frame(cv::Rect(322, 0, 318, 180)), r(cv::Rect(2, 0, 318, 180)), cv::NORM_INF),
            0);
  cv::Mat composed;
  ComposeSideBySide(l, r, &composed);
  EXPECT_EQ(cv::norm(composed, frame, cv::NORM_INF), 0);
}

cv::Mat Frame(int w, int h, int i) {
  cv::Mat m(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(m, {i * 4, 20}, {i * 4 + 30, 60}, {0, 0, 255}, cv::FILLED);
  return m;
}

TEST(VideoWriter, ReadsBackWithTheFrameCountAndSize) {
  TempDir dir("video");
  const std::string path = dir.File("out.mp4");
  {
    Mp4VideoWriter v(path, 320, 240, 10.0);
    for (int i = 0; i < 12; ++i) v.Write(Frame(320, 240, i));
    EXPECT_FALSE(std::filesystem::exists(path)) << "the video appears only when closed";
    v.Close();
    EXPECT_EQ(v.frames_written(), 12);
  }
  ASSERT_TRUE(std::filesystem::exists(path));
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1) << "no temporary file left behind";
  cv::VideoCapture cap(path, cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_WIDTH), 320);
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_HEIGHT), 240);
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_COUNT), 12);
  const int fourcc = static_cast<int>(cap.get(cv::CAP_PROP_FOURCC));
  const std::string codec{static_cast<char>(fourcc & 0xff), static_cast<char>((fourcc >> 8) & 0xff),
                          static_cast<char>((fourcc >> 16) & 0xff),
                          static_cast<char>((fourcc >> 24) & 0xff)};
  EXPECT_TRUE(codec == "avc1" || codec == "h264" || codec == "H264") << codec;
  int read = 0;
  cv::Mat f;
  while (cap.read(f)) {
    EXPECT_EQ(f.size(), cv::Size(320, 240));
    // Frame i has a red box at columns 4i..4i+30, rows 20..60, on white.
    const cv::Vec3b red = f.at<cv::Vec3b>(40, read * 4 + 15), white = f.at<cv::Vec3b>(150, 200);
    EXPECT_LT(red[0], 60);
    EXPECT_GT(red[2], 190);
    EXPECT_GT(white[0], 230);
    ++read;
  }
  EXPECT_EQ(read, 12);
  // Browsers decode 8-bit 4:2:0 H.264: the avcC box's profile_idc is 100 (High) or below, never
  // 244 (High 4:4:4, which FFmpeg picks for yuv444p input).
  const std::string bytes = semloc::testing::ReadFile(path);
  const size_t avcc = bytes.find("avcC");
  ASSERT_NE(avcc, std::string::npos);
  const int profile_idc = static_cast<uint8_t>(bytes[avcc + 5]);
  EXPECT_TRUE(profile_idc == 66 || profile_idc == 77 || profile_idc == 100) << profile_idc;
  // The index comes before the media data ("faststart"): playable while downloading.
  EXPECT_LT(bytes.find("moov"), bytes.find("mdat"));
}

TEST(VideoWriter, CreatesAMissingFolder) {
  TempDir dir("video");
  const std::string path = (dir.path() / "a" / "b" / "out.mp4").string();
  Mp4VideoWriter v(path, 64, 48);
  v.Write(Frame(64, 48, 0));
  v.Close();
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_EQ(WriteSnapshot(Frame(64, 48, 1), (dir.path() / "snap" / "s").string(), "amcl", 23),
            (dir.path() / "snap" / "s" / "amcl_0023.png").string());
  EXPECT_FALSE(cv::imread((dir.path() / "snap" / "s" / "amcl_0023.png").string()).empty());
}

TEST(VideoWriter, AnUnwritableFolderIsAClearError) {
  for (const std::string path : {"/proc/semloc_no_such/out.mp4", "/proc/out.mp4"}) {
    try {
      Mp4VideoWriter v(path, 64, 48);
      FAIL() << path << " opened";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::filesystem::path(path).parent_path().string()), std::string::npos)
          << what;
    }
  }
  EXPECT_THROW(WriteSnapshot(Frame(64, 48, 0), "/proc/semloc_no_such", "x", 1), InputError);
  EXPECT_THROW(Mp4VideoWriter("/tmp/odd.mp4", 65, 48), InputError);
}

TEST(VideoWriter, LeavesNothingWithoutClose) {
  TempDir dir("video");
  const std::string path = dir.File("out.mp4");
  {
    Mp4VideoWriter v(path, 64, 48);
    v.Write(Frame(64, 48, 0));
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
  Mp4VideoWriter v(path, 64, 48);
  EXPECT_THROW(v.Write(Frame(32, 48, 0)), std::invalid_argument);
  EXPECT_THROW(v.Close(), std::runtime_error);  // no frame
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

// The paper world (generator seed 3), its ground-truth grid and an AMCL of `particles` on
// it: what the recorder tests run a short trial in.
struct PaperTrialSetup {
  explicit PaperTrialSetup(int particles) {
    GeneratorParams gp;
    gp.template_name = "paper";
    gp.seed = 3;
    world = GenerateWorld(gp);
    grid = RasterizeWorld(world);
    amcl.max_particles = particles;
    map = MakeAmclMap(grid, amcl.laser_likelihood_max_dist);
    sim.lidar = LidarParamsFor(sim.robot);
  }
  World world;
  OccupancyGrid grid;
  AmclParams amcl;
  std::shared_ptr<const AmclMap> map;
  SimulationParams sim;
};

// A short AMCL trial in the paper world, recorded: one video frame per filter update and the
// snapshots asked for.
TEST(VideoTrialRecorder, RecordsATrialAsVideoAndSnapshots) {
  const PaperTrialSetup s(3000);
  const World& world = s.world;
  const OccupancyGrid& grid = s.grid;
  TrialParams tp;
  tp.max_iterations = 6;
  const LandmarkMap landmarks = LandmarksFromWorld(world);
  TempDir dir("video");
  TrialVideoOptions opt;
  opt.video_path = dir.File("trial/amcl.mp4");
  opt.snapshot_dir = dir.File("snaps");
  opt.snapshot_iterations = {0, 2, 5};  // 0: the initial belief
  opt.render.width = 640;
  opt.render.height = 360;
  TrialRecorder recorder(grid, &landmarks, "amcl", opt);
  LocalizationTrial trial(world, s.map, s.sim, s.amcl, TrialStartPose(world, s.sim, 7, 0), 7, tp);
  trial.SetObserver(recorder.Observer());
  const TrialResult result = trial.Run();
  recorder.Close();
  // One frame for the initial belief, then one per filter update.
  EXPECT_EQ(recorder.frames_recorded(), result.summary.iterations + 1);
  ASSERT_EQ(recorder.snapshots_written().size(), 3u);
  EXPECT_EQ(recorder.snapshots_written()[0], SnapshotPath(opt.snapshot_dir, "amcl", 0));
  EXPECT_EQ(recorder.snapshots_written()[2], SnapshotPath(opt.snapshot_dir, "amcl", 5));
  const cv::Mat snap = cv::imread(recorder.snapshots_written()[0]);
  EXPECT_EQ(snap.size(), cv::Size(640, 360));
  cv::VideoCapture cap(opt.video_path, cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_COUNT), result.summary.iterations + 1);
}

// With a look-around the video shows the turn first: one frame per look-around frame step
// (2 pi / 0.45 rad: 14 of them, the first at the start), without a belief and without
// snapshots; the snapshots of the iterations are the same files as without the turn.
TEST(VideoTrialRecorder, ALookAroundIsShownBeforeTheInitialBelief) {
  const PaperTrialSetup s(1000);
  TrialParams tp;
  tp.max_iterations = 3;
  tp.look_around_rad = 2.0 * M_PI;
  TempDir dir("video_turn");
  TrialVideoOptions opt;
  opt.video_path = dir.File("amcl.mp4");
  opt.snapshot_dir = dir.File("snaps");
  opt.snapshot_iterations = {0, 1};
  opt.render.width = 320;
  opt.render.height = 180;
  TrialRecorder recorder(s.grid, nullptr, "amcl", opt);
  LocalizationTrial trial(s.world, s.map, s.sim, s.amcl, TrialStartPose(s.world, s.sim, 7, 0), 7,
                          tp);
  int turn_frames = 0, belief_frames = 0;
  double last_turn_s = 0.0, first_belief_s = 0.0;
  const TrialObserver record = recorder.Observer();
  trial.SetObserver([&](const TrialFrame& f) {
    if (f.iteration == kLookAroundIteration) {
      EXPECT_EQ(f.filter, nullptr);
      EXPECT_EQ(belief_frames, 0) << "the turn comes first";
      ++turn_frames;
      last_turn_s = f.sim_time_s;
    } else {
      ASSERT_NE(f.filter, nullptr);
      if (belief_frames++ == 0) first_belief_s = f.sim_time_s;
    }
    record(f);
  });
  const TrialResult result = trial.Run();
  recorder.Close();
  EXPECT_EQ(turn_frames, static_cast<int>(std::ceil(2.0 * M_PI / tp.look_around_frame_step_rad)));
  EXPECT_EQ(belief_frames, result.summary.iterations + 1);
  EXPECT_GT(first_belief_s, last_turn_s);
  EXPECT_EQ(recorder.frames_recorded(), turn_frames + belief_frames);
  ASSERT_EQ(recorder.snapshots_written().size(), 2u);
  EXPECT_EQ(recorder.snapshots_written()[0], SnapshotPath(opt.snapshot_dir, "amcl", 0));
  cv::VideoCapture cap(opt.video_path, cv::CAP_FFMPEG);
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_COUNT), turn_frames + belief_frames);
}

}  // namespace
}  // namespace semloc

namespace semloc {
namespace {

TEST(CliDemo, WritesVideoSnapshotsMapAndReport) {
  testing::TempDir d("demo");
  const auto r = testing::RunCli("demo -o " + d.File("out"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"amcl_vs_semantic+.mp4", "semantic_map.png", "paper.png", "report.md",
                        "amcl.json", "semantic+.json", "snapshots/amcl_vs_semantic+_0000.png",
                        "snapshots/amcl_vs_semantic+_0040.png"}) {
    EXPECT_TRUE(std::filesystem::exists(d.File(std::string("out/") + f))) << f;
  }
  cv::VideoCapture video(d.File("out/amcl_vs_semantic+.mp4"));
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_WIDTH), 1280);
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_HEIGHT), 720);
  EXPECT_NE(testing::ReadFile(d.File("out/report.md")).find("semantic+"), std::string::npos);
}

}  // namespace
}  // namespace semloc
