#include "render/topdown_renderer.h"

#include <GLES3/gl3.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "render/world_render.h"

namespace semloc {

namespace {

// Every vertex: world x, y, then r, g, b, a (the grid quad puts its texture u, v in r, g).
constexpr int kFloatsPerVertex = 6;

// World to clip space for a TopDownView of a width x height framebuffer, packed as
// (sx, bx, sy, by): ndc = (x sx + bx, y sy + by). Image row 0 goes to the framebuffer's row 0
// (glReadPixels' first row), so the read-back needs no flip.
constexpr char kShapeVertexShader[] = R"(#version 300 es
layout(location = 0) in vec2 a_world;
layout(location = 1) in vec4 a_color;
uniform vec4 u_xform;
uniform float u_point_px;
out vec4 v_color;
void main() {
  gl_Position = vec4(a_world.x * u_xform.x + u_xform.y, a_world.y * u_xform.z + u_xform.w, 0.0, 1.0);
  gl_PointSize = u_point_px;
  v_color = a_color;
}
)";
constexpr char kShapeFragmentShader[] = R"(#version 300 es
precision mediump float;
in vec4 v_color;
out vec4 o_color;
void main() { o_color = v_color; }
)";
constexpr char kGridVertexShader[] = R"(#version 300 es
layout(location = 0) in vec2 a_world;
layout(location = 1) in vec4 a_uv;
uniform vec4 u_xform;
out vec2 v_uv;
void main() {
  gl_Position = vec4(a_world.x * u_xform.x + u_xform.y, a_world.y * u_xform.z + u_xform.w, 0.0, 1.0);
  v_uv = a_uv.xy;
}
)";
constexpr char kGridFragmentShader[] = R"(#version 300 es
precision mediump float;
in vec2 v_uv;
uniform sampler2D u_grid;
out vec4 o_color;
void main() { o_color = vec4(texture(u_grid, v_uv).rgb, 1.0); }
)";

cv::Scalar Bgr(const Rgb& c) { return cv::Scalar(c.b, c.g, c.r); }

// Grey levels as map_server shows them: free white, occupied black, unknown grey.
uint8_t CellGrey(int8_t c) {
  return c < 0 ? 205 : static_cast<uint8_t>(255 - std::min<int>(100, c) * 255 / 100);
}

uint64_t GridHash(const OccupancyGrid& g) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (int8_t c : g.cells) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ull;
  return h;
}

Rgb Lerp(const Rgb& a, const Rgb& b, double t) {
  auto mix = [t](uint8_t x, uint8_t y) {
    return static_cast<uint8_t>(std::lround(x + (static_cast<double>(y) - x) * t));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

// Position of w * N on the colour scale: 0 cold, 0.5 uniform, 1 hot.
double WeightScale(const TopDownStyle& s, double weight, double weight_sum, size_t count) {
  if (!(weight_sum > 0.0) || count == 0) return 0.5;
  const double relative = weight / weight_sum * static_cast<double>(count);
  if (!(relative > 0.0)) return 0.0;
  const double t = 0.5 + 0.5 * std::log(relative) / std::log(std::max(s.weight_range, 1.0001));
  return std::clamp(t, 0.0, 1.0);
}

Rgb ScaleColor(const TopDownStyle& s, double t) {
  return t < 0.5 ? Lerp(s.weight_cold, s.weight_uniform, 2.0 * t)
                 : Lerp(s.weight_uniform, s.weight_hot, 2.0 * t - 1.0);
}

void PushVertex(std::vector<float>& v, double x, double y, const Rgb& c, float alpha) {
  v.insert(v.end(), {static_cast<float>(x), static_cast<float>(y), c.r / 255.0f, c.g / 255.0f,
                     c.b / 255.0f, alpha});
}

cv::Point ToCv(const cv::Point2d& p) {
  // OpenCV draws with integer coordinates at pixel centres; TopDownView's pixel c spans [c, c+1).
  return {static_cast<int>(std::floor(p.x)), static_cast<int>(std::floor(p.y))};
}

void PutTextHalo(cv::Mat& img, const std::string& text, cv::Point org, double scale,
                 const cv::Scalar& color, int thickness = 1) {
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, {255, 255, 255}, thickness + 2,
              cv::LINE_AA);
  cv::putText(img, text, org, cv::FONT_HERSHEY_SIMPLEX, scale, color, thickness, cv::LINE_AA);
}

std::string Format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

// A translucent white panel for text.
void Panel(cv::Mat& img, const cv::Rect& r, double opacity) {
  const cv::Rect clipped = r & cv::Rect(0, 0, img.cols, img.rows);
  if (clipped.empty()) return;
  cv::Mat roi = img(clipped);
  cv::Mat white(roi.size(), roi.type(), cv::Scalar(255, 255, 255));
  cv::addWeighted(white, opacity, roi, 1.0 - opacity, 0.0, roi);
  cv::rectangle(img, clipped, {120, 120, 120}, 1);
}

}  // namespace

TopDownView FitTopDownView(const OccupancyGrid& g, int width, int height, int margin_px,
                           int left_reserve_px, int right_reserve_px) {
  const double wm = std::max(g.width * g.resolution_m, 1e-3);
  const double hm = std::max(g.height * g.resolution_m, 1e-3);
  const double avail_w = std::max(1, width - 2 * margin_px);
  const double avail_h = std::max(1, height - 2 * margin_px);
  TopDownView v;
  v.ppm = std::min(avail_w / wm, avail_h / hm);
  v.min_x_m = g.origin.x;
  v.max_y_m = g.origin.y + hm;
  v.offset_x_px = 0.5 * (width - wm * v.ppm);
  v.offset_y_px = 0.5 * (height - hm * v.ppm);
  const double between = width - left_reserve_px - right_reserve_px;
  const double map_w = wm * v.ppm;
  if (map_w <= between) {
    v.offset_x_px = left_reserve_px + 0.5 * (between - map_w);
  } else {
    // Clear the right column as far as the margin allows (the HUD is translucent).
    v.offset_x_px =
        std::clamp(width - right_reserve_px - map_w, static_cast<double>(margin_px), v.offset_x_px);
  }
  return v;
}

TopDownView TopDownRenderer::View(const OccupancyGrid& grid) const {
  const TopDownStyle& st = params_.style;
  const int left = static_cast<int>(st.hud_column_share * params_.width);
  const int right = static_cast<int>(st.inset_width_share * params_.width) + 16;
  return FitTopDownView(grid, params_.width, params_.height, params_.margin_px, left, right);
}

void CheckTopDownRender(const TopDownRenderParams& p) {
  auto bad = [](int v) { return v < 16 || v > 8192 || v % 2 != 0; };
  if (bad(p.width) || bad(p.height)) {
    throw std::invalid_argument("top-down frame " + std::to_string(p.width) + "x" +
                                std::to_string(p.height) +
                                ": width and height must be even and within 16..8192 "
                                "(H.264 yuv420p needs even sizes)");
  }
  if (p.margin_px < 0) throw std::invalid_argument("top-down margin_px must be >= 0");
}

Rgb ParticleWeightColor(const TopDownStyle& style, double weight, double weight_sum, size_t count) {
  return ScaleColor(style, WeightScale(style, weight, weight_sum, count));
}

TopDownRenderer::TopDownRenderer(const TopDownRenderParams& params, const EglContextOptions& egl)
    : params_((CheckTopDownRender(params), params)), egl_(egl) {
  egl_.MakeCurrent();
  shape_program_ = GlProgram(kShapeVertexShader, kShapeFragmentShader);
  grid_program_ = GlProgram(kGridVertexShader, kGridFragmentShader);
  u_shape_xform_ = shape_program_.Uniform("u_xform");
  u_point_px_ = shape_program_.Uniform("u_point_px");
  u_grid_xform_ = grid_program_.Uniform("u_xform");
  u_grid_tex_ = grid_program_.Uniform("u_grid");

  glGenFramebuffers(1, &fbo_);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glGenRenderbuffers(1, &rb_color_);
  glBindRenderbuffer(GL_RENDERBUFFER, rb_color_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, params_.width, params_.height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_color_);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    throw std::runtime_error("top-down renderer: framebuffer incomplete");
  }
  glGenTextures(1, &grid_tex_);
  glGenBuffers(1, &vbo_);
  glGenVertexArrays(1, &vao_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, kFloatsPerVertex * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, kFloatsPerVertex * sizeof(float),
                        reinterpret_cast<const void*>(2 * sizeof(float)));
  CheckGlError("top-down renderer setup");
  rgba_.resize(static_cast<size_t>(params_.width) * params_.height * 4);
}

TopDownRenderer::~TopDownRenderer() {
  egl_.MakeCurrent();
  glDeleteVertexArrays(1, &vao_);
  glDeleteBuffers(1, &vbo_);
  glDeleteTextures(1, &grid_tex_);
  glDeleteRenderbuffers(1, &rb_color_);
  glDeleteFramebuffers(1, &fbo_);
}

void TopDownRenderer::UploadGrid(const OccupancyGrid& g) {
  const uint64_t hash = GridHash(g);
  if (&g == grid_key_ && g.width == grid_w_ && g.height == grid_h_ && hash == grid_hash_) return;
  // Rows bottom-up as in the grid: texture v = 0 is the grid's row 0 (smallest y). Unpack
  // alignment 1: rows of any width.
  std::vector<uint8_t> grey(g.cells.size());
  for (size_t i = 0; i < g.cells.size(); ++i) grey[i] = CellGrey(g.cells[i]);
  glBindTexture(GL_TEXTURE_2D, grid_tex_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, g.width, g.height, 0, GL_RED, GL_UNSIGNED_BYTE,
               grey.data());
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_G, GL_RED);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_SWIZZLE_B, GL_RED);
  // Mipmaps: a map larger than the panel is averaged, not decimated, so thin walls stay
  // visible as grey lines instead of flickering in and out.
  glGenerateMipmap(GL_TEXTURE_2D);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  CheckGlError("top-down grid upload");
  grid_key_ = &g;
  grid_w_ = g.width;
  grid_h_ = g.height;
  grid_hash_ = hash;
}

void TopDownRenderer::DrawGl(const TopDownScene& s, const TopDownView& v) {
  const TopDownStyle& st = params_.style;
  const OccupancyGrid& g = *s.grid;
  const double W = params_.width, H = params_.height;
  const float xform[4] = {static_cast<float>(2.0 * v.ppm / W),
                          static_cast<float>(2.0 * (v.offset_x_px - v.min_x_m * v.ppm) / W - 1.0),
                          static_cast<float>(-2.0 * v.ppm / H),
                          static_cast<float>(2.0 * (v.offset_y_px + v.max_y_m * v.ppm) / H - 1.0)};

  // --- Vertices: grid quad, landmark fills, particle ticks, particles, scan endpoints.
  vertices_.clear();
  const double x0 = g.origin.x, y0 = g.origin.y;
  const double x1 = x0 + g.width * g.resolution_m, y1 = y0 + g.height * g.resolution_m;
  vertices_.insert(vertices_.end(), {static_cast<float>(x0), static_cast<float>(y0), 0, 0, 0, 0,
                                     static_cast<float>(x1), static_cast<float>(y0), 1, 0, 0, 0,
                                     static_cast<float>(x0), static_cast<float>(y1), 0, 1, 0, 0,
                                     static_cast<float>(x1), static_cast<float>(y1), 1, 1, 0, 0});
  const size_t landmark_first = vertices_.size() / kFloatsPerVertex;
  if (s.landmarks) {
    for (const Landmark& l : s.landmarks->All()) {
      const Polygon box = OrientedBox({l.centroid.x, l.centroid.y, l.yaw_rad},
                                      std::max(l.length_m, 0.1), std::max(l.width_m, 0.1));
      const Rgb c = ObjectClassColor(l.cls);
      for (int k : {0, 1, 2, 0, 2, 3})
        PushVertex(vertices_, box[k].x, box[k].y, c, st.landmark_fill_alpha);
    }
  }
  const size_t landmark_count = vertices_.size() / kFloatsPerVertex - landmark_first;

  // Particles cold to hot (a counting sort on the colour scale), so the heavy ones are drawn
  // last and stay visible where hypotheses overlap.
  const size_t n = s.particle_x_m.size();
  double weight_sum = 0.0;
  for (float w : s.particle_weight) weight_sum += w;
  constexpr int kBuckets = 64;
  bucket_of_.resize(n);
  bucket_start_.assign(kBuckets + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    const double t = WeightScale(st, s.particle_weight[i], weight_sum, n);
    const int b = std::min(kBuckets - 1, static_cast<int>(t * kBuckets));
    bucket_of_[i] = static_cast<uint8_t>(b);
    ++bucket_start_[b + 1];
  }
  for (int b = 0; b < kBuckets; ++b) bucket_start_[b + 1] += bucket_start_[b];
  order_.resize(n);
  for (size_t i = 0; i < n; ++i) order_[bucket_start_[bucket_of_[i]]++] = static_cast<uint32_t>(i);

  const size_t scan_first = vertices_.size() / kFloatsPerVertex;
  for (const Vec2& p : s.scan_endpoints) PushVertex(vertices_, p.x, p.y, st.scan, 1.0f);

  // --- Draw.
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glViewport(0, 0, params_.width, params_.height);
  glDisable(GL_DEPTH_TEST);
  glClearColor(205 / 255.0f, 205 / 255.0f, 205 / 255.0f, 1.0f);  // unknown grey
  glClear(GL_COLOR_BUFFER_BIT);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices_.size() * sizeof(float)),
               vertices_.data(), GL_STREAM_DRAW);

  glUseProgram(grid_program_.id());
  glUniform4fv(u_grid_xform_, 1, xform);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, grid_tex_);
  glUniform1i(u_grid_tex_, 0);
  glDisable(GL_BLEND);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);

  glUseProgram(shape_program_.id());
  glUniform4fv(u_shape_xform_, 1, xform);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glUniform1f(u_point_px_, 1.0f);
  if (landmark_count) glDrawArrays(GL_TRIANGLES, landmark_first, landmark_count);
  glDisable(GL_BLEND);
  if (!s.scan_endpoints.empty()) {
    glUniform1f(u_point_px_, st.scan_px);
    glDrawArrays(GL_POINTS, scan_first, s.scan_endpoints.size());
  }
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, params_.width, params_.height, GL_RGBA, GL_UNSIGNED_BYTE, rgba_.data());
  CheckGlError("top-down render");

  // The particles are splatted into the read-back image on the CPU, cold to hot: a dot and a
  // heading tick each. Plain loops on purpose: llvmpipe sets up every GL point, line or
  // triangle at about 1-2 us, so 10,000 particles as GL points and lines cost 35-45 ms a frame
  // (measured; 20-25 ms even as one triangle each) against about 1 ms here, and the GL way
  // missed the 30 frames/s target.
  const int W_px = params_.width, H_px = params_.height;
  uint8_t* img = rgba_.data();
  auto put = [&](int c, int r, const Rgb& col) {
    if (c < 0 || r < 0 || c >= W_px || r >= H_px) return;
    uint8_t* p = img + (static_cast<size_t>(r) * W_px + c) * 4;
    p[0] = col.r;
    p[1] = col.g;
    p[2] = col.b;
  };
  const int dot_lo = -static_cast<int>((st.particle_px - 1.0f) / 2.0f);
  const int dot_hi = dot_lo + std::max(1, static_cast<int>(std::lround(st.particle_px))) - 1;
  const int tick_steps = static_cast<int>(std::lround(st.heading_tick_px));
  for (uint32_t i : order_) {
    const Rgb c = ParticleWeightColor(st, s.particle_weight[i], weight_sum, n);
    const cv::Point2d p = v.ToPixel({s.particle_x_m[i], s.particle_y_m[i]});
    const int pc = static_cast<int>(std::floor(p.x)), pr = static_cast<int>(std::floor(p.y));
    if (pc < -tick_steps || pr < -tick_steps || pc >= W_px + tick_steps ||
        pr >= H_px + tick_steps) {
      continue;
    }
    const double dc = std::cos(s.particle_yaw_rad[i]), dr = -std::sin(s.particle_yaw_rad[i]);
    for (int k = 1; k <= tick_steps; ++k) {
      put(static_cast<int>(std::floor(p.x + k * dc)), static_cast<int>(std::floor(p.y + k * dr)),
          c);
    }
    for (int r = dot_lo; r <= dot_hi; ++r) {
      for (int q = dot_lo; q <= dot_hi; ++q) put(pc + q, pr + r, c);
    }
  }
}

void TopDownRenderer::DrawOverlay(const TopDownScene& s, const TopDownView& v, cv::Mat& img) const {
  const TopDownStyle& st = params_.style;
  // Text scales with the panel: 0.7 at 1280x720, 0.4 on a 640-wide side-by-side panel.
  const double font = std::clamp(std::min(img.rows / 900.0, img.cols / 1600.0), 0.35, 0.7);

  // Landmark outlines and labels.
  if (s.landmarks) {
    for (const Landmark& l : s.landmarks->All()) {
      const Polygon box = OrientedBox({l.centroid.x, l.centroid.y, l.yaw_rad},
                                      std::max(l.length_m, 0.1), std::max(l.width_m, 0.1));
      std::vector<cv::Point> pts;
      for (const Vec2& p : box) pts.push_back(ToCv(v.ToPixel(p)));
      cv::polylines(img, pts, true, Bgr(ObjectClassColor(l.cls)) * 0.8, 1, cv::LINE_AA);
    }
    if (st.landmark_labels) {
      for (const Landmark& l : s.landmarks->All()) {
        const cv::Point c = ToCv(v.ToPixel(l.centroid));
        const double half_m = 0.5 * std::max(l.length_m, l.width_m);
        const int dy = static_cast<int>(half_m * v.ppm) + 3;
        PutTextHalo(img, std::string(ObjectClassName(l.cls)), {c.x - 12, c.y - dy}, 0.8 * font,
                    Bgr(ObjectClassColor(l.cls)) * 0.75);
      }
    }
  }

  // Ground truth: the robot (disc and heading) in a light red box, as in the paper.
  if (s.truth) {
    const cv::Point c = ToCv(v.ToPixel(s.truth->Position()));
    const int half_box = std::max(6, static_cast<int>(0.5 * st.truth_box_m * v.ppm));
    cv::rectangle(img, {c.x - half_box, c.y - half_box}, {c.x + half_box, c.y + half_box},
                  Bgr(st.truth_box), 2, cv::LINE_AA);
    const int r = std::max(4, static_cast<int>(std::lround(st.robot_radius_m * v.ppm)));
    cv::circle(img, c, r, Bgr(st.truth), 2, cv::LINE_AA);
    const cv::Point head(c.x + static_cast<int>(std::lround(1.6 * r * std::cos(s.truth->yaw_rad))),
                         c.y - static_cast<int>(std::lround(1.6 * r * std::sin(s.truth->yaw_rad))));
    cv::line(img, c, head, Bgr(st.truth), 2, cv::LINE_AA);
  }

  // The twins of the estimate: a thin ring and the heading in the estimate's colour.
  for (const Pose2& t : s.twins) {
    const cv::Point2d c = v.ToPixel(t.Position());
    const double len = std::max(14.0, 0.6 * v.ppm);
    const cv::Point2d tip(c.x + len * std::cos(t.yaw_rad), c.y - len * std::sin(t.yaw_rad));
    const int radius = static_cast<int>(std::lround(std::max(6.0, 0.3 * v.ppm)));
    cv::circle(img, ToCv(c), radius, {255, 255, 255}, 3, cv::LINE_AA);
    cv::circle(img, ToCv(c), radius, Bgr(st.estimate), 1, cv::LINE_AA);
    cv::arrowedLine(img, ToCv(c), ToCv(tip), Bgr(st.estimate), 1, cv::LINE_AA, 0, 0.35);
  }

  // The estimate: the heaviest cluster's mean and its 2-sigma ellipse (xy block).
  if (s.estimate) {
    const cv::Point2d c = v.ToPixel(s.estimate->Position());
    const Eigen::Matrix2d cov = s.estimate_covariance.topLeftCorner<2, 2>();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const Eigen::Vector2d ev = eig.eigenvalues().cwiseMax(0.0);
    const Eigen::Vector2d major = eig.eigenvectors().col(1);
    const double a_px = std::max(3.0, st.ellipse_sigma * std::sqrt(ev(1)) * v.ppm);
    const double b_px = std::max(3.0, st.ellipse_sigma * std::sqrt(ev(0)) * v.ppm);
    // Image rows grow downwards: the angle flips sign.
    const double angle_deg = -std::atan2(major.y(), major.x()) * 180.0 / M_PI;
    const cv::RotatedRect ellipse(
        cv::Point2f(static_cast<float>(c.x), static_cast<float>(c.y)),
        cv::Size2f(static_cast<float>(2 * a_px), static_cast<float>(2 * b_px)),
        static_cast<float>(angle_deg));
    cv::ellipse(img, ellipse, {255, 255, 255}, 4, cv::LINE_AA);
    cv::ellipse(img, ellipse, Bgr(st.estimate), 2, cv::LINE_AA);
    const double len = std::max(14.0, 0.6 * v.ppm);
    const cv::Point2d tip(c.x + len * std::cos(s.estimate->yaw_rad),
                          c.y - len * std::sin(s.estimate->yaw_rad));
    cv::arrowedLine(img, ToCv(c), ToCv(tip), Bgr(st.estimate), 2, cv::LINE_AA, 0, 0.35);
  }

  // Camera inset, bottom right: the image with its instance masks tinted in the class colour
  // of their detection, and a label per detection at the mask's centroid.
  if (s.camera && s.camera->intrinsics.width > 0 && s.camera->intrinsics.height > 0 &&
      s.camera->rgb.size() ==
          static_cast<size_t>(s.camera->intrinsics.width) * s.camera->intrinsics.height * 3) {
    const RgbdFrame& f = *s.camera;
    const int cw = f.intrinsics.width, ch = f.intrinsics.height;
    cv::Mat rgb(ch, cw, CV_8UC3, const_cast<uint8_t*>(f.rgb.data()));
    cv::Mat cam;
    cv::cvtColor(rgb, cam, cv::COLOR_RGB2BGR);
    const bool has_ids = f.instance_ids.size() == static_cast<size_t>(cw) * ch;
    struct Blob {
      double sx = 0, sy = 0;
      int n = 0;
    };
    std::vector<Blob> blobs(f.detections.size());
    if (has_ids && !f.detections.empty()) {
      uint16_t max_id = 0;
      for (const Detection& d : f.detections) max_id = std::max(max_id, d.instance_id);
      std::vector<int> det_of_id(max_id + 1, -1);
      for (size_t k = 0; k < f.detections.size(); ++k) {
        if (f.detections[k].instance_id)
          det_of_id[f.detections[k].instance_id] = static_cast<int>(k);
      }
      const float a = st.mask_alpha;
      for (int y = 0; y < ch; ++y) {
        auto* row = cam.ptr<cv::Vec3b>(y);
        const uint16_t* ids = &f.instance_ids[static_cast<size_t>(y) * cw];
        for (int x = 0; x < cw; ++x) {
          const uint16_t id = ids[x];
          if (id == 0 || id > max_id || det_of_id[id] < 0) continue;
          const int k = det_of_id[id];
          const Rgb c = ObjectClassColor(f.detections[k].cls);
          row[x] = {static_cast<uint8_t>((1 - a) * row[x][0] + a * c.b),
                    static_cast<uint8_t>((1 - a) * row[x][1] + a * c.g),
                    static_cast<uint8_t>((1 - a) * row[x][2] + a * c.r)};
          blobs[k].sx += x;
          blobs[k].sy += y;
          ++blobs[k].n;
        }
      }
    }
    const int iw = std::max(32, static_cast<int>(st.inset_width_share * img.cols));
    const int ih = std::max(24, iw * ch / cw);
    if (iw + 8 < img.cols && ih + 8 < img.rows) {
      const cv::Rect r(img.cols - iw - 8, img.rows - ih - 8, iw, ih);
      cv::resize(cam, img(r), r.size(), 0, 0, cv::INTER_AREA);
      const double sx = static_cast<double>(iw) / cw, sy = static_cast<double>(ih) / ch;
      for (size_t k = 0; k < blobs.size(); ++k) {
        if (blobs[k].n == 0) continue;
        const Detection& d = f.detections[k];
        const std::string label =
            std::string(ObjectClassName(d.cls)) + Format(" %.2f", d.confidence);
        int base = 0;
        const int tw = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.8 * font, 1, &base).width;
        // At the mask's centroid, kept inside the inset.
        const int cx = r.x + static_cast<int>(blobs[k].sx / blobs[k].n * sx) - tw / 2;
        const int cy = r.y + static_cast<int>(blobs[k].sy / blobs[k].n * sy);
        const cv::Point org(std::clamp(cx, r.x + 2, std::max(r.x + 2, r.x + r.width - tw - 2)),
                            std::clamp(cy, r.y + std::min(30, r.height - 4), r.y + r.height - 4));
        PutTextHalo(img, label, org, 0.8 * font, Bgr(ObjectClassColor(d.cls)) * 0.6);
      }
      cv::rectangle(img, r, {40, 40, 40}, 2);
      PutTextHalo(img, "camera", {r.x + 4, r.y + 16}, 0.8 * font, {40, 40, 40});
    }
  }

  // HUD, top left.
  const TopDownHud& h = s.hud;
  std::vector<std::string> lines;
  lines.push_back(h.method.empty() ? std::string("localization") : h.method);
  if (h.iteration < 0) {
    // A look-around: the robot turns in place before the filter has a belief.
    lines.push_back(Format("looking around   t = %.1f s", h.sim_time_s));
    lines.push_back("particles -");
    lines.push_back("Max_weight -");
  } else {
    lines.push_back("iteration " + std::to_string(h.iteration) +
                    Format("   t = %.1f s", h.sim_time_s));
    lines.push_back("particles " + std::to_string(s.particle_x_m.size()));
    lines.push_back(Format("Max_weight %.3f", h.max_weight));
  }
  if (std::isfinite(h.error_m)) {
    lines.push_back(Format("error %.2f m", h.error_m) +
                    (std::isfinite(h.error_yaw_rad)
                         ? Format(" / %.1f deg", std::abs(h.error_yaw_rad) * 180.0 / M_PI)
                         : std::string()));
  } else {
    lines.push_back("error -");
  }
  if (!h.status.empty()) lines.push_back(h.status);
  const int line_h = static_cast<int>(std::lround(26 * font / 0.6));
  int text_w = 0;
  for (const std::string& l : lines) {
    int base = 0;
    text_w = std::max(text_w, cv::getTextSize(l, cv::FONT_HERSHEY_SIMPLEX, font, 1, &base).width);
  }
  const int legend_h = line_h;
  const cv::Rect hud(6, 6, std::max(text_w, 170) + 16,
                     line_h * static_cast<int>(lines.size()) + legend_h + 10);
  Panel(img, hud, 0.8);
  for (size_t i = 0; i < lines.size(); ++i) {
    const int y = hud.y + 4 + line_h * static_cast<int>(i + 1) - line_h / 4;
    cv::putText(img, lines[i], {hud.x + 8, y}, cv::FONT_HERSHEY_SIMPLEX,
                i == 0 ? 1.15 * font : font, {20, 20, 20}, i == 0 ? 2 : 1, cv::LINE_AA);
  }
  // The particle colour scale: weight relative to uniform.
  const int ly = hud.y + hud.height - legend_h / 2 - 6;
  const int lx0 = hud.x + 8;
  const int lx1 = lx0 + std::max(text_w, 170) - 70;
  for (int x = lx0; x <= lx1; ++x) {
    const Rgb c = ScaleColor(st, static_cast<double>(x - lx0) / std::max(1, lx1 - lx0));
    cv::line(img, {x, ly - 5}, {x, ly + 5}, Bgr(c), 1);
  }
  cv::putText(img, "weight", {lx1 + 6, ly + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.8 * font, {20, 20, 20},
              1, cv::LINE_AA);

  DrawScaleBar(img, v.ppm);
}

void TopDownRenderer::Render(const TopDownScene& s, cv::Mat out) {
  if (!s.grid || s.grid->width <= 0 || s.grid->height <= 0) {
    throw std::invalid_argument("TopDownScene: no occupancy grid");
  }
  const size_t n = s.particle_x_m.size();
  if (s.particle_y_m.size() != n || s.particle_yaw_rad.size() != n ||
      s.particle_weight.size() != n) {
    throw std::invalid_argument("TopDownScene: particle arrays of unequal length");
  }
  if (out.type() != CV_8UC3 || out.cols != params_.width || out.rows != params_.height) {
    throw std::invalid_argument("TopDownRenderer::Render: output must be 8-bit BGR " +
                                std::to_string(params_.width) + "x" +
                                std::to_string(params_.height));
  }
  egl_.MakeCurrent();
  UploadGrid(*s.grid);
  const TopDownView view = View(*s.grid);
  DrawGl(s, view);
  const cv::Mat rgba(params_.height, params_.width, CV_8UC4, rgba_.data());
  cv::cvtColor(rgba, out, cv::COLOR_RGBA2BGR);  // out keeps its buffer (same size and type)
  DrawOverlay(s, view, out);
}

const cv::Mat& TopDownRenderer::Render(const TopDownScene& s) {
  if (frame_.empty()) frame_.create(params_.height, params_.width, CV_8UC3);
  Render(s, frame_);
  return frame_;
}

void ComposeSideBySide(const cv::Mat& left, const cv::Mat& right, cv::Mat* frame) {
  if (left.size() != right.size() || left.type() != CV_8UC3 || right.type() != CV_8UC3) {
    throw std::invalid_argument("ComposeSideBySide: panels must be 8-bit BGR of one size");
  }
  frame->create(left.rows, 2 * left.cols, CV_8UC3);
  left.copyTo((*frame)(cv::Rect(0, 0, left.cols, left.rows)));
  right.copyTo((*frame)(cv::Rect(left.cols, 0, right.cols, right.rows)));
  cv::line(*frame, {left.cols - 1, 0}, {left.cols - 1, left.rows - 1}, {60, 60, 60}, 2);
}

void RenderSideBySide(TopDownRenderer& r, const TopDownScene& left, const TopDownScene& right,
                      cv::Mat* frame) {
  const int w = r.params().width, h = r.params().height;
  frame->create(h, 2 * w, CV_8UC3);
  r.Render(left, (*frame)(cv::Rect(0, 0, w, h)));
  r.Render(right, (*frame)(cv::Rect(w, 0, w, h)));
  cv::line(*frame, {w - 1, 0}, {w - 1, h - 1}, {60, 60, 60}, 2);
}

}  // namespace semloc
