#include "sim/physics_world.h"

#include <box2d/b2_distance.h>
#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "sim/physics_fixture_tags.h"

namespace semloc {

namespace {

using physics_tags::EncodeTag;
using physics_tags::IsCloserHit;
using physics_tags::kBlocksRobot;
using physics_tags::kCutsScanPlane;
using physics_tags::kRobotBody;
using physics_tags::ToB2;

double Length(const b2Vec2& v) { return std::hypot(static_cast<double>(v.x), v.y); }

// The roles of a part of z-range [z_min, z_max]: the categories it needs, 0 if none.
uint16 PartCategories(double z_min, double z_max, const PhysicsParams& p) {
  uint16 bits = 0;
  if (z_min < p.robot_z_max_m && z_max > p.robot_z_min_m) bits |= kBlocksRobot;
  if (z_min <= p.scan_plane_z_m && p.scan_plane_z_m <= z_max) bits |= kCutsScanPlane;
  return bits;
}

void AddFixture(b2Body* body, const b2Shape& shape, uint16 categories, uintptr_t tag,
                double friction) {
  b2FixtureDef def;
  def.shape = &shape;
  def.friction = static_cast<float>(friction);
  def.restitution = 0.0f;
  def.density = 0.0f;
  def.filter.categoryBits = categories;
  // Obstacles pair only with the robot; a see-only part pairs with nothing.
  def.filter.maskBits = (categories & kBlocksRobot) ? kRobotBody : 0;
  def.userData.pointer = tag;
  body->CreateFixture(&def);
}

// The shape of a part of an object whose pose is `frame` in the frame the shape is wanted in (the
// world's for static furniture, the identity for a person's own body), or false for a degenerate
// part.
bool PartShapeIn(const Pose2& frame, const Part& part, b2PolygonShape* box, b2CircleShape* circle) {
  const Pose2 pose = frame.Compose(part.offset);
  if (part.shape == PartShape::kBox) {
    if (!(part.size_x_m > 0 && part.size_y_m > 0)) return false;
    box->SetAsBox(static_cast<float>(0.5 * part.size_x_m), static_cast<float>(0.5 * part.size_y_m),
                  ToB2(pose.Position()), static_cast<float>(pose.yaw_rad));
    return true;
  }
  if (!(part.radius_m > 0)) return false;
  circle->m_p = ToB2(pose.Position());
  circle->m_radius = static_cast<float>(part.radius_m);
  return true;
}

// Keeps the closest static scan-plane fixture along the ray (IsCloserHit breaks ties); people
// are offered apart (CastScanRay). It never clips the ray (returns 1): every fixture the ray
// meets is reported with the same input segment, so the answer is the minimum over all hits
// whatever the tree's visiting order, exactly what ScanFan computes from its buckets. Clipping
// would save a few leaf tests but makes a tie depend on the order (a clipped circle test can
// reject an equally close hit by rounding).
class ClosestScanHit final : public b2RayCastCallback {
 public:
  explicit ClosestScanHit(const b2Body* static_body) : static_body_(static_body) {}
  float ReportFixture(b2Fixture* fixture, const b2Vec2&, const b2Vec2&, float fraction) override {
    if ((fixture->GetFilterData().categoryBits & kCutsScanPlane) == 0) return -1.0f;
    if (fixture->GetBody() != static_body_) return -1.0f;  // people: cast apart
    Offer(fraction, fixture->GetUserData().pointer);
    return 1.0f;
  }
  void Offer(float fraction, uintptr_t tag) {
    if (!hit_ || IsCloserHit(fraction, tag, fraction_, tag_)) {
      fraction_ = fraction;
      tag_ = tag;
      hit_ = true;
    }
  }
  const b2Body* static_body_;
  bool hit_ = false;
  float fraction_ = 1.0f;
  uintptr_t tag_ = 0;
};

// True when a robot-blocking shape at xf lies closer than `clearance` to the probe polygon
// (core shapes, no Box2D skin).
bool Blocks(const b2DistanceProxy& probe, const b2Transform& probe_xf, const b2Shape& shape,
            const b2Transform& xf, float clearance) {
  b2DistanceInput in;
  in.proxyA = probe;
  in.proxyB.Set(&shape, 0);
  in.transformA = probe_xf;
  in.transformB = xf;
  in.useRadii = false;
  b2SimplexCache cache;
  cache.count = 0;
  b2DistanceOutput out;
  b2Distance(&out, &cache, &in);
  // Core distance less the true radius: a circle's radius, a polygon's none (its m_radius is
  // Box2D's collision skin, not geometry).
  const float radius = shape.GetType() == b2Shape::e_circle ? shape.m_radius : 0.0f;
  return out.distance - radius < clearance || out.distance <= 0.0f;
}

// Looks for any static robot-blocking fixture overlapping a polygon. People are tested apart
// (PoseIsFree), from their path pose: most of them have no broadphase proxy.
class OverlapQuery final : public b2QueryCallback {
 public:
  OverlapQuery(const b2Body* static_body, const b2PolygonShape& probe, const b2Transform& probe_xf,
               float clearance)
      : static_body_(static_body), probe_xf_(probe_xf), clearance_(clearance) {
    probe_proxy_.Set(&probe, 0);
  }
  bool ReportFixture(b2Fixture* fixture) override {
    if ((fixture->GetFilterData().categoryBits & kBlocksRobot) == 0) return true;
    if (fixture->GetBody() != static_body_) return true;
    if (Blocks(probe_proxy_, probe_xf_, *fixture->GetShape(), static_body_->GetTransform(),
               clearance_)) {
      blocked_ = true;
      return false;
    }
    return true;
  }
  bool blocked_ = false;

 private:
  const b2Body* static_body_;
  b2DistanceProxy probe_proxy_;
  b2Transform probe_xf_;
  float clearance_;
};

}  // namespace

PhysicsWorld::PhysicsWorld(const World& world, const RobotDescription& robot,
                           const PhysicsParams& params)
    : params_(params), robot_(robot), world_(std::make_unique<b2World>(b2Vec2(0.0f, 0.0f))) {
  world_->SetAllowSleeping(false);
  world_->SetContinuousPhysics(true);
  BuildWalls(world);
  BuildObjects(world);
  BuildRobot();
  // Pair the new proxies now rather than in the first Step(): Box2D queries the tree once for
  // every proxy created since the last step (b2BroadPhase::UpdatePairs), ~2600 static ones in
  // a 200-room hotel, ~3 ms that would land in the first step of a timed run. All of them are
  // fixtures of the one static body, so no pair comes of it but the robot's. A step of zero
  // time integrates nothing (b2World::Step skips Solve and TOI for dt = 0).
  world_->Step(0.0f, params_.velocity_iterations, params_.position_iterations);
}

PhysicsWorld::~PhysicsWorld() = default;
PhysicsWorld::PhysicsWorld(PhysicsWorld&&) noexcept = default;
PhysicsWorld& PhysicsWorld::operator=(PhysicsWorld&&) noexcept = default;

void PhysicsWorld::BuildWalls(const World& world) {
  std::unordered_map<int, int> index_of_id;
  for (size_t i = 0; i < world.walls.size(); ++i) {
    index_of_id.emplace(world.walls[i].id, static_cast<int>(i));
  }
  for (const WallPiece& piece : SolidWallPieces(world)) {
    const uint16 bits = PartCategories(0.0, piece.height_m, params_);
    const Vec2 d = piece.b - piece.a;
    const double len = d.Norm();
    if (bits == 0 || !(len > 0) || !(piece.thickness_m > 0)) continue;
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(0.5 * len), static_cast<float>(0.5 * piece.thickness_m),
                 ToB2((piece.a + piece.b) * 0.5), static_cast<float>(std::atan2(d.y, d.x)));
    const auto it = index_of_id.find(piece.wall_id);
    AddFixture(StaticBody(), box, bits, EncodeTag(SurfaceKind::kWall, it->second),
               params_.friction);
  }
}

b2Body* PhysicsWorld::StaticBody() {
  if (static_body_ == nullptr) {
    b2BodyDef def;
    def.type = b2_staticBody;  // at the origin: its fixtures are in world coordinates
    static_body_ = world_->CreateBody(&def);
  }
  return static_body_;
}

void PhysicsWorld::BuildObjects(const World& world) {
  for (size_t i = 0; i < world.objects.size(); ++i) {
    const WorldObject& obj = world.objects[i];
    const bool moves = obj.dynamic;
    std::vector<std::pair<size_t, uint16>> used;
    for (size_t k = 0; k < obj.parts.size(); ++k) {
      const uint16 bits = PartCategories(obj.parts[k].z_min_m, obj.parts[k].z_max_m, params_);
      if (bits != 0) used.push_back({k, bits});
    }
    if (used.empty() && !moves) continue;
    b2Body* body = nullptr;
    // The parts' shapes are given in their body's frame: the world's for the static body, the
    // person's own for a person.
    Pose2 frame = obj.pose;
    if (moves) {
      // Out of the step until it comes near the robot (SteerBody): no proxies yet.
      b2BodyDef def;
      def.type = b2_kinematicBody;
      def.position = ToB2(obj.pose.Position());
      def.angle = static_cast<float>(obj.pose.yaw_rad);
      def.enabled = false;
      body = world_->CreateBody(&def);
      frame = Pose2{};
    } else {
      body = StaticBody();
    }
    const uintptr_t tag = EncodeTag(SurfaceKind::kObject, static_cast<int>(i));
    double reach = 0.0;
    for (const auto& [k, bits] : used) {
      b2PolygonShape box;
      b2CircleShape circle;
      if (!PartShapeIn(frame, obj.parts[k], &box, &circle)) continue;
      if (obj.parts[k].shape == PartShape::kBox) {
        AddFixture(body, box, bits, tag, params_.friction);
        for (int v = 0; v < box.m_count; ++v) reach = std::max(reach, Length(box.m_vertices[v]));
      } else {
        AddFixture(body, circle, bits, tag, params_.friction);
        reach = std::max(reach, Length(circle.m_p) + circle.m_radius);
      }
    }
    if (moves) {
      Walker w;
      w.body = body;
      w.object_index = static_cast<int>(i);
      w.waypoints = obj.waypoints;
      w.speed_mps = std::max(0.0, obj.speed_mps);
      w.position = obj.pose.Position();
      w.yaw_rad = obj.pose.yaw_rad;
      w.body_yaw_rad = obj.pose.yaw_rad;
      w.reach_m = reach;
      // The walk starts toward the waypoint most nearly straight ahead (lowest index on a tie):
      // the generator faces each person along its corridor toward the far end.
      const Vec2 heading{std::cos(w.yaw_rad), std::sin(w.yaw_rad)};
      double best = -2.0;
      for (size_t k = 0; k < w.waypoints.size(); ++k) {
        const Vec2 to = w.waypoints[k] - w.position;
        const double n = to.Norm();
        const double c = n > 1e-9 ? heading.Dot(to) / n : -1.0;
        if (c > best) {
          best = c;
          w.target = k;
        }
      }
      people_.push_back(std::move(w));
    }
  }
}

void PhysicsWorld::BuildRobot() {
  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.fixedRotation = false;
  def.bullet = false;
  def.allowSleep = false;
  robot_body_ = world_->CreateBody(&def);
  // Box2D collides polygons grown by a skin of b2_polygonRadius (1 cm); shrink the core by it
  // so the robot's collision outline is its footprint (with 1 cm corner rounding). Obstacles
  // keep their true core, which the ray cast sees, so the robot stops about 1 cm short.
  b2PolygonShape box;
  const double hx = 0.5 * robot_.footprint_length_m, hy = 0.5 * robot_.footprint_width_m;
  const double skin = b2_polygonRadius;
  box.SetAsBox(static_cast<float>(hx - skin), static_cast<float>(hy - skin),
               b2Vec2(static_cast<float>(robot_.footprint_offset_x_m), 0.0f), 0.0f);
  b2FixtureDef fd;
  fd.shape = &box;
  fd.density = static_cast<float>(robot_.mass_kg / (4.0 * (hx - skin) * (hy - skin)));
  fd.friction = static_cast<float>(params_.friction);
  fd.restitution = 0.0f;
  fd.filter.categoryBits = kRobotBody;
  fd.filter.maskBits = kBlocksRobot;
  robot_body_->CreateFixture(&fd);
  robot_reach_m_ = std::hypot(std::abs(robot_.footprint_offset_x_m) + hx, hy);
}

void PhysicsWorld::ResetRobot(const Pose2& pose) {
  robot_body_->SetTransform(b2Vec2(static_cast<float>(pose.x), static_cast<float>(pose.y)),
                            static_cast<float>(pose.yaw_rad));
  robot_body_->SetLinearVelocity(b2Vec2(0.0f, 0.0f));
  robot_body_->SetAngularVelocity(0.0f);
  cmd_v_mps_ = 0.0;
  cmd_w_radps_ = 0.0;
}

void PhysicsWorld::SetRobotVelocity(double v_mps, double w_radps) {
  cmd_v_mps_ = v_mps;
  cmd_w_radps_ = w_radps;
}

void PhysicsWorld::ApplyRobotCommand(double dt_s) {
  // Box2D moves the centre of mass (the footprint centre, 0.064 m behind the base origin) by
  // dt * v and turns the body by dt * w. Choose v so that the base origin moves along the chord
  // of the commanded arc: dt * v_cmd along the mid-step heading (the midpoint rule, exact to
  // second order), plus the swing of the centre about the origin, (R(a + dt w) - R(a)) c.
  const double yaw = robot_body_->GetAngle();
  const double mid = yaw + 0.5 * dt_s * cmd_w_radps_;
  const b2Vec2 lc = robot_body_->GetLocalCenter();
  const double c0 = std::cos(yaw), s0 = std::sin(yaw);
  const double c1 = std::cos(yaw + dt_s * cmd_w_radps_), s1 = std::sin(yaw + dt_s * cmd_w_radps_);
  const double swing_x = ((c1 - c0) * lc.x - (s1 - s0) * lc.y) / dt_s;
  const double swing_y = ((s1 - s0) * lc.x + (c1 - c0) * lc.y) / dt_s;
  const double vx = cmd_v_mps_ * std::cos(mid) + swing_x;
  const double vy = cmd_v_mps_ * std::sin(mid) + swing_y;
  robot_body_->SetLinearVelocity(b2Vec2(static_cast<float>(vx), static_cast<float>(vy)));
  robot_body_->SetAngularVelocity(static_cast<float>(cmd_w_radps_));
}

void PhysicsWorld::WalkPath(Walker& w, double dt_s) const {
  const size_t n = w.waypoints.size();
  if (n > 0 && w.speed_mps > 0) {
    double remaining = w.speed_mps * dt_s;
    // Consume whole legs that end within this step; a loop shorter than one step's walk is
    // capped at two laps so a degenerate loop cannot spin.
    for (size_t guard = 0; remaining > 0 && guard < 2 * n + 2; ++guard) {
      const Vec2 to = w.waypoints[w.target] - w.position;
      const double len = std::sqrt(to.x * to.x + to.y * to.y);
      if (len > remaining) {
        w.position = w.position + to * (remaining / len);
        // A leg is straight: its heading, once known, holds until the next waypoint.
        if (!w.leg_heading) w.yaw_rad = std::atan2(to.y, to.x);
        w.leg_heading = true;
        break;
      }
      w.position = w.waypoints[w.target];
      remaining -= len;
      if (n == 1) break;  // a single waypoint: walk there and stand
      w.target = (w.target + 1) % n;
      const Vec2 next = w.waypoints[w.target] - w.position;
      w.leg_heading = std::sqrt(next.x * next.x + next.y * next.y) > 1e-9;
      if (w.leg_heading) w.yaw_rad = std::atan2(next.y, next.x);
    }
  }
  // The shown heading turns toward the leg's at a bounded rate (the position follows the loop
  // exactly; only the heading lags).
  if (w.body_yaw_rad != w.yaw_rad) {
    const double turn = NormalizeAngle(w.yaw_rad - w.body_yaw_rad);
    const double max_turn = params_.person_max_turn_radps * dt_s;
    w.body_yaw_rad =
        std::abs(turn) <= max_turn ? w.yaw_rad : w.body_yaw_rad + std::copysign(max_turn, turn);
  }
}

bool PhysicsWorld::YieldsToRobot(Walker& w, double dt_s) const {
  if (params_.person_yield_gap_m <= 0.0 || w.speed_mps <= 0.0 || w.waypoints.empty()) return false;
  const b2Vec2 rp = robot_body_->GetPosition();
  const double dx = rp.x - w.position.x, dy = rp.y - w.position.y;
  const double gap = std::sqrt(dx * dx + dy * dy) - w.reach_m - robot_reach_m_;
  // Ahead: the robot's centre within the cone about the direction the person walks (the
  // current leg's heading, toward its target waypoint).
  const Vec2 to = w.waypoints[w.target] - w.position;
  const double walk_yaw = to.Norm() > 1e-9 ? std::atan2(to.y, to.x) : w.yaw_rad;
  const bool ahead =
      std::abs(NormalizeAngle(std::atan2(dy, dx) - walk_yaw)) <= params_.person_yield_cone_rad;
  if (gap < params_.person_yield_gap_m && ahead && w.waited_s < params_.person_max_wait_s) {
    w.waited_s += dt_s;
    return true;
  }
  // The wait ends when the way is clear; a person that gave up waits again only after that.
  if (gap >= params_.person_yield_gap_m || !ahead) w.waited_s = 0.0;
  return false;
}

void PhysicsWorld::SteerBody(Walker& w, double dt_s) {
  // Bounding circles: the gap could close at the person's speed plus the robot's fastest point.
  const b2Vec2 rp = robot_body_->GetPosition();
  const double dx = w.position.x - rp.x, dy = w.position.y - rp.y;
  const double gap = std::sqrt(dx * dx + dy * dy) - w.reach_m - robot_reach_m_;
  const double closing =
      w.speed_mps + std::abs(cmd_v_mps_) + std::abs(cmd_w_radps_) * robot_reach_m_;
  const double wake_m = 0.1 + closing * (params_.person_wake_horizon_s + 2.0 * dt_s);
  if (!w.in_step && gap < wake_m) {
    w.body->SetTransform(ToB2(w.position), static_cast<float>(w.body_yaw_rad));
    w.body->SetEnabled(true);
    w.in_step = true;
  } else if (w.in_step && gap > wake_m + 0.2) {
    w.body->SetEnabled(false);  // drops its proxies and contacts
    w.in_step = false;
  }
}

b2Transform PhysicsWorld::PersonTransform(size_t i) const {
  const Walker& w = people_[i];
  if (w.in_step) return w.body->GetTransform();
  return b2Transform(ToB2(w.position), b2Rot(static_cast<float>(w.body_yaw_rad)));
}

void PhysicsWorld::Step(double dt_s) {
  if (!(dt_s > 0 && dt_s < 1.0)) {
    throw std::invalid_argument("PhysicsWorld::Step: dt_s must be in (0, 1) s, got " +
                                std::to_string(dt_s));
  }
  ApplyRobotCommand(dt_s);
  for (Walker& w : people_) {
    SteerBody(w, dt_s);  // from where the person stands before the step
    if (!YieldsToRobot(w, dt_s)) WalkPath(w, dt_s);
    if (!w.in_step) continue;
    // Steer the body onto the path: the velocities that carry it exactly onto the new pose.
    const b2Vec2 p = w.body->GetPosition();
    w.body->SetLinearVelocity(b2Vec2(static_cast<float>((w.position.x - p.x) / dt_s),
                                     static_cast<float>((w.position.y - p.y) / dt_s)));
    w.body->SetAngularVelocity(
        static_cast<float>(NormalizeAngle(w.body_yaw_rad - w.body->GetAngle()) / dt_s));
  }
  world_->Step(static_cast<float>(dt_s), params_.velocity_iterations, params_.position_iterations);
  time_s_ += dt_s;
}

Pose2 PhysicsWorld::RobotPose() const {
  const b2Vec2 p = robot_body_->GetPosition();
  return {p.x, p.y, NormalizeAngle(robot_body_->GetAngle())};
}

void PhysicsWorld::RobotVelocity(double* v_mps, double* w_radps) const {
  const b2Vec2 v = robot_body_->GetLinearVelocityFromLocalPoint(b2Vec2(0.0f, 0.0f));
  const double yaw = robot_body_->GetAngle();
  *v_mps = std::cos(yaw) * v.x + std::sin(yaw) * v.y;
  *w_radps = robot_body_->GetAngularVelocity();
}

bool PhysicsWorld::RobotInContact() const {
  for (const b2ContactEdge* e = robot_body_->GetContactList(); e != nullptr; e = e->next) {
    if (e->contact->IsTouching() && e->contact->IsEnabled()) return true;
  }
  return false;
}

bool PhysicsWorld::PoseIsFree(const Pose2& pose, double clearance_m) const {
  b2PolygonShape probe;
  const double hx = 0.5 * robot_.footprint_length_m, hy = 0.5 * robot_.footprint_width_m;
  probe.SetAsBox(static_cast<float>(hx), static_cast<float>(hy),
                 b2Vec2(static_cast<float>(robot_.footprint_offset_x_m), 0.0f), 0.0f);
  const b2Transform xf(b2Vec2(static_cast<float>(pose.x), static_cast<float>(pose.y)),
                       b2Rot(static_cast<float>(pose.yaw_rad)));
  b2AABB box;
  probe.ComputeAABB(&box, xf, 0);
  const float margin = static_cast<float>(std::max(0.0, clearance_m));
  box.lowerBound -= b2Vec2(margin, margin);
  box.upperBound += b2Vec2(margin, margin);
  OverlapQuery query(static_body_, probe, xf, margin);
  world_->QueryAABB(&query, box);
  if (query.blocked_) return false;
  b2DistanceProxy probe_proxy;
  probe_proxy.Set(&probe, 0);
  // People: the probe is the footprint box, so its reach is the robot's, grown by the
  // clearance; 0.05 m more keeps the quick reject clear of float rounding.
  const double reach = robot_reach_m_ + margin + 0.05;
  for (size_t i = 0; i < people_.size(); ++i) {
    const Walker& w = people_[i];
    const double dx = w.position.x - pose.x, dy = w.position.y - pose.y;
    if (dx * dx + dy * dy > (reach + w.reach_m) * (reach + w.reach_m)) continue;
    const b2Transform person_xf = PersonTransform(i);
    for (b2Fixture* f = w.body->GetFixtureList(); f != nullptr; f = f->GetNext()) {
      if ((f->GetFilterData().categoryBits & kBlocksRobot) == 0) continue;
      if (Blocks(probe_proxy, xf, *f->GetShape(), person_xf, margin)) return false;
    }
  }
  return true;
}

RayHit PhysicsWorld::CastScanRay(const Vec2& origin, const Vec2& unit_dir,
                                 double max_range_m) const {
  ClosestScanHit cb(static_body_);
  const b2Vec2 p1 = ToB2(origin);
  const b2Vec2 p2 = physics_tags::ScanRayEnd(origin, unit_dir, max_range_m);
  if (p1 == p2) return RayHit{};
  world_->RayCast(&cb, p1, p2);
  // People, in or out of the step, from where their legs are (PersonTransform). A person whose
  // bounding circle stays 1 cm clear of the segment cannot be hit.
  b2RayCastInput input;
  input.p1 = p1;
  input.p2 = p2;
  input.maxFraction = 1.0f;
  const double sx = static_cast<double>(p2.x) - p1.x, sy = static_cast<double>(p2.y) - p1.y;
  const double seg2 = sx * sx + sy * sy;
  for (size_t i = 0; i < people_.size(); ++i) {
    const Walker& w = people_[i];
    const double px = w.position.x - p1.x, py = w.position.y - p1.y;
    const double t = std::clamp((px * sx + py * sy) / seg2, 0.0, 1.0);
    const double ex = px - t * sx, ey = py - t * sy;
    const double reach = w.reach_m + 0.01;
    if (ex * ex + ey * ey > reach * reach) continue;
    const b2Transform xf = PersonTransform(i);
    for (b2Fixture* f = w.body->GetFixtureList(); f != nullptr; f = f->GetNext()) {
      if ((f->GetFilterData().categoryBits & kCutsScanPlane) == 0) continue;
      b2RayCastOutput out;
      if (f->GetShape()->RayCast(&out, input, xf, 0)) {
        cb.Offer(out.fraction, f->GetUserData().pointer);
      }
    }
  }
  if (!cb.hit_) return RayHit{};
  return physics_tags::MakeRayHit(p1, p2, cb.fraction_, cb.tag_);
}

Pose2 PhysicsWorld::PersonPose(size_t i) const {
  const Walker& w = people_[i];
  if (w.in_step) {
    const b2Body* b = w.body;
    return {b->GetPosition().x, b->GetPosition().y, NormalizeAngle(b->GetAngle())};
  }
  // The path pose (the legs are cast and tested at its float rounding, PersonTransform).
  return {w.position.x, w.position.y, NormalizeAngle(w.body_yaw_rad)};
}

void PhysicsWorld::WriteDynamicPoses(World& world) const {
  for (size_t i = 0; i < people_.size(); ++i) {
    world.objects[static_cast<size_t>(people_[i].object_index)].pose = PersonPose(i);
  }
}

}  // namespace semloc
