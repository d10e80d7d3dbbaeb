#include "src/nav/greedy_follower.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace bn {

namespace {

// habitat-sim GreedyFollower.h constants.
constexpr float kCloseToObstacleM = 0.2f;
constexpr float kCollisionCost = 0.25f;
constexpr float kGoodEnoughReward = 0.99f;
constexpr int8_t kErrorCode = -1;  // history entry for an ERROR answer

struct Plan {
  enum Kind { kUnreachable, kStop, kPrimitive } kind = kPrimitive;
  std::vector<Action> primitive;  // empty with kPrimitive = no acceptable primitive (stuck)
};

// Reward of turning `turns` times (already applied to `turned`) and then stepping forward. The wall
// proximity term only lowers a reward, so it is evaluated only when the reward could beat `best`: the
// choice is exactly habitat's, with fewer distance-to-wall queries.
float Reward(const NavMesh& nav, const GreedyFollowerConfig& cfg, const AgentPose& turned, const NavGoals& goals,
             float geodesic_now, size_t turns, float best) {
  bool collided = false;
  const AgentPose moved = StepAgent(nav, turned, Action::kMoveForward, cfg.dynamics, &collided);
  const float geodesic_after = nav.GeodesicDistance(moved.position, goals);
  // Progress is divided by the step so the reward does not depend on the step size (habitat's comment).
  const double progress = static_cast<double>(geodesic_now - geodesic_after) / cfg.dynamics.forward_step_m;
  const float base = -0.0125f * static_cast<float>(turns) - (collided ? kCollisionCost : 0.f);
  const float upper = static_cast<float>(progress + base);
  if (!(upper > best)) return upper;
  const float obstacle_m = nav.DistanceToObstacle(moved.position, static_cast<float>(1.1 * kCloseToObstacleM));
  return static_cast<float>(progress + (base - (obstacle_m < kCloseToObstacleM ? 0.05f : 0.f)));
}

// habitat's nextBestPrimAlong.
Plan BestPlan(const NavMesh& nav, const GreedyFollowerConfig& cfg, const AgentPose& pose, const NavGoals& goals,
              float geodesic_now) {
  Plan plan;
  if (std::isinf(geodesic_now)) {
    plan.kind = Plan::kUnreachable;
    return plan;
  }
  if (static_cast<double>(geodesic_now) < static_cast<double>(cfg.goal_radius_m)) {
    plan.kind = Plan::kStop;
    return plan;
  }
  float best = -kCollisionCost;  // the minimum acceptable reward: colliding without progress
  AgentPose left = pose, right = pose;
  size_t turns = 0;
  const double turn_rad = static_cast<double>(cfg.dynamics.turn_angle_deg) * (M_PI / 180.0);
  // A float accumulator compared with the double pi, as in habitat: for 30 deg this runs n = 0..6.
  for (float angle = 0; angle < M_PI; angle += turn_rad) {
    const float r_left = Reward(nav, cfg, left, goals, geodesic_now, turns, best);
    if (r_left > best) {
      best = r_left;
      plan.primitive.assign(turns, Action::kTurnLeft);
      plan.primitive.push_back(Action::kMoveForward);
    }
    // With no turn both primitives are the same forward step, so the right one can never win.
    const float r_right = turns == 0 ? r_left : Reward(nav, cfg, right, goals, geodesic_now, turns, best);
    if (r_right > best) {
      best = r_right;
      plan.primitive.assign(turns, Action::kTurnRight);
      plan.primitive.push_back(Action::kMoveForward);
    }
    if (best > kGoodEnoughReward) break;
    left = StepAgent(nav, left, Action::kTurnLeft, cfg.dynamics);
    right = StepAgent(nav, right, Action::kTurnRight, cfg.dynamics);
    ++turns;
  }
  return plan;
}

bool AllClose(const std::vector<Vec3f>& a, const Vec3f* b, size_t n) {
  if (a.size() != n) return false;
  auto close = [](float x, float y) { return std::fabs(x - y) <= 1e-8 + 1e-5 * std::fabs(y); };
  for (size_t i = 0; i < n; ++i) {
    if (!close(b[i].x, a[i].x) || !close(b[i].y, a[i].y) || !close(b[i].z, a[i].z)) return false;
  }
  return true;
}

}  // namespace

const char* FollowerStatusName(FollowerStatus status) {
  switch (status) {
    case FollowerStatus::kOk: return "ok";
    case FollowerStatus::kUnreachable: return "unreachable";
    case FollowerStatus::kStuck: return "stuck";
    case FollowerStatus::kTooLong: return "too_long";
  }
  return "unknown";
}

GreedyFollower::GreedyFollower(const NavMesh& navmesh, const GreedyFollowerConfig& config)
    : navmesh_(&navmesh), config_(config) {}

void GreedyFollower::Reset() {
  history_.clear();
  queued_.clear();
}

FollowerDecision GreedyFollower::NextAction(const AgentPose& pose, const Vec3f* goals, size_t num_goals) {
  if (!AllClose(last_goals_, goals, num_goals) || goals_.size() != num_goals) {
    Reset();
    last_goals_.assign(goals, goals + num_goals);
    goals_ = navmesh_->PrepareGoals(goals, num_goals);
  }
  FollowerDecision d;
  d.geodesic_m = navmesh_->GeodesicDistance(pose.position, goals_);

  int8_t code = kErrorCode;
  if (config_.fix_thrashing && !queued_.empty()) {
    code = static_cast<int8_t>(queued_.back());
    queued_.pop_back();
  } else {
    Plan plan = BestPlan(*navmesh_, config_, pose, goals_, d.geodesic_m);
    if (plan.kind == Plan::kUnreachable) {
      d.status = FollowerStatus::kUnreachable;
    } else if (plan.kind == Plan::kStop) {
      code = static_cast<int8_t>(Action::kStop);
    } else if (plan.primitive.empty()) {
      d.status = FollowerStatus::kStuck;
    } else {
      // Thrashing: the last `threshold` answers alternate LEFT/RIGHT; then play the whole primitive.
      const int threshold = config_.thrashing_threshold;
      bool thrashing = config_.fix_thrashing && static_cast<int>(history_.size()) >= threshold && threshold > 0;
      if (thrashing) {
        int8_t last = history_.back();
        thrashing = last == int8_t(Action::kTurnLeft) || last == int8_t(Action::kTurnRight);
        for (int i = 2; i <= threshold && thrashing; ++i) {
          const int8_t prev = history_[history_.size() - i];
          thrashing = (prev == int8_t(Action::kTurnRight) && last == int8_t(Action::kTurnLeft)) ||
                      (prev == int8_t(Action::kTurnLeft) && last == int8_t(Action::kTurnRight));
          last = prev;
        }
      }
      if (thrashing) {
        queued_.assign(plan.primitive.rbegin(), plan.primitive.rend());
        code = static_cast<int8_t>(queued_.back());
        queued_.pop_back();
      } else {
        code = static_cast<int8_t>(plan.primitive.front());
      }
    }
  }
  history_.push_back(code);
  if (static_cast<int>(history_.size()) > std::max(config_.thrashing_threshold, 1)) history_.erase(history_.begin());
  d.action = code == kErrorCode ? Action::kStop : static_cast<Action>(code);
  return d;
}

FollowerPath FindFollowerPath(const NavMesh& navmesh, const GreedyFollowerConfig& config, const AgentPose& start,
                              const Vec3f* goals, size_t num_goals, int max_actions) {
  FollowerPath out;
  const NavGoals prepared = navmesh.PrepareGoals(goals, num_goals);
  AgentPose pose = start;
  while (true) {
    const float geodesic = navmesh.GeodesicDistance(pose.position, prepared);
    const Plan plan = BestPlan(navmesh, config, pose, prepared, geodesic);
    if (plan.kind == Plan::kUnreachable) {
      out.status = FollowerStatus::kUnreachable;
      break;
    }
    if (plan.kind == Plan::kStop) {
      out.actions.push_back(Action::kStop);
      out.status = FollowerStatus::kOk;
      break;
    }
    if (plan.primitive.empty()) {
      out.status = FollowerStatus::kStuck;
      break;
    }
    for (Action a : plan.primitive) {
      pose = StepAgent(navmesh, pose, a, config.dynamics);
      out.actions.push_back(a);
    }
    if (static_cast<int>(out.actions.size()) >= max_actions) {
      out.status = FollowerStatus::kTooLong;
      break;
    }
  }
  out.end_pose = pose;
  return out;
}

int OptimalActionCount(const NavMesh& navmesh, const GreedyFollowerConfig& config, const AgentPose& start,
                       const Vec3f* goals, size_t num_goals, int* goal_index, int max_actions) {
  if (goal_index) *goal_index = -1;
  std::vector<float> dist(num_goals);
  for (size_t i = 0; i < num_goals; ++i) dist[i] = navmesh.GeodesicDistance(start.position, goals[i]);
  std::vector<size_t> order(num_goals);
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return dist[a] < dist[b]; });
  for (size_t i : order) {
    if (std::isinf(dist[i])) break;
    const FollowerPath path = FindFollowerPath(navmesh, config, start, &goals[i], 1, max_actions);
    if (path.status == FollowerStatus::kOk) {
      if (goal_index) *goal_index = static_cast<int>(i);
      return static_cast<int>(path.actions.size());
    }
  }
  return -1;
}

}  // namespace bn
