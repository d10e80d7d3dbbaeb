#pragma once
// habitat-sim's GreedyGeodesicFollower (GreedyFollower.cpp), re-implemented on our NavMesh: at each step
// try the motion primitives [LEFT]*n + [FORWARD] and [RIGHT]*n + [FORWARD] (n while n*turn < 180 deg,
// evaluated with habitat's float accumulation, which for 30 deg includes n = 6), score each by geodesic
// progress minus penalties for length, collision and wall proximity, and take the best one's first action.
// Used as the low-level controller (ShortestPathFollower) and for ASPL's optimal action count.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "src/core/agent.h"
#include "src/nav/agent_dynamics.h"
#include "src/nav/navmesh.h"

namespace bn {

enum class FollowerStatus {
  kOk = 0,
  kUnreachable,  // no goal reachable from the pose (habitat: geodesic = inf -> ERROR)
  kStuck,        // every primitive scores below "collide without progress" (habitat: empty choice -> ERROR)
  kTooLong,      // FindFollowerPath: no STOP within max_actions
};
const char* FollowerStatusName(FollowerStatus status);

struct GreedyFollowerConfig {
  float goal_radius_m = 0.25f;  // STOP once the geodesic distance is < this
  DynamicsConfig dynamics;      // the actions it plans with (must match the agent's)
  bool fix_thrashing = true;    // after `thrashing_threshold` alternating L/R, play out a whole primitive
  int thrashing_threshold = 16;
};

struct FollowerDecision {
  Action action = Action::kStop;  // STOP as well when status != kOk
  FollowerStatus status = FollowerStatus::kOk;
  float geodesic_m = 0;  // geodesic distance from the pose to the nearest goal
};

// Per-episode follower state (the thrashing history and the goals' navmesh projection).
// Not thread-safe itself; one per episode slot. The NavMesh must outlive it.
class GreedyFollower {
 public:
  GreedyFollower(const NavMesh& navmesh, const GreedyFollowerConfig& config);

  // The next action towards the nearest goal. The history is reset when the goals change (habitat's
  // next_action_along compares goals with np.allclose).
  FollowerDecision NextAction(const AgentPose& pose, const Vec3f* goals, size_t num_goals);
  FollowerDecision NextAction(const AgentPose& pose, const Vec3f& goal) { return NextAction(pose, &goal, 1); }
  void Reset();

 private:
  const NavMesh* navmesh_;
  GreedyFollowerConfig config_;
  std::vector<Vec3f> last_goals_;
  NavGoals goals_;
  std::vector<int8_t> history_;  // the last `thrashing_threshold` answers (Action values, -1 = error)
  std::vector<Action> queued_;   // rest of a primitive being played out (reversed)
};

struct FollowerPath {
  FollowerStatus status = FollowerStatus::kOk;
  std::vector<Action> actions;  // when kOk: ends with the final STOP (habitat's find_path incl. None)
  AgentPose end_pose;           // pose after replaying `actions` with StepAgent
};

// habitat's find_path: plans and executes whole primitives until STOP. Deterministic; replaying
// `actions` through StepAgent from `start` reproduces `end_pose` exactly.
FollowerPath FindFollowerPath(const NavMesh& navmesh, const GreedyFollowerConfig& config, const AgentPose& start,
                              const Vec3f* goals, size_t num_goals, int max_actions = 5000);

// The optimal action count of calc_opt_acts.py (ASPL): goals sorted by geodesic distance from the start,
// the first one whose FindFollowerPath succeeds gives len(actions) including STOP. -1 when none does.
// `goal_index` (optional) gets the goal used.
int OptimalActionCount(const NavMesh& navmesh, const GreedyFollowerConfig& config, const AgentPose& start,
                       const Vec3f* goals, size_t num_goals, int* goal_index = nullptr, int max_actions = 5000);

}  // namespace bn
