#include "src/nav/agent_dynamics.h"

#include <cmath>

#include "src/core/config_keys.h"

namespace bn {

namespace {
constexpr float kPi = 3.14159265358979323846f;
constexpr float kDegToRad = kPi / 180.f;
}  // namespace

const KeyTable<DynamicsConfig>& DynamicsConfigKeys() {
  static const KeyTable<DynamicsConfig> keys =
      KeyTable<DynamicsConfig>("DynamicsConfig")
          .Number("sim.forward_step_m", &DynamicsConfig::forward_step_m, ConfigRange::OpenClosed(0, 10),
                  "MOVE_FORWARD distance (the paper's text says 0.20; the code uses 0.25)")
          .Number("sim.turn_angle_deg", &DynamicsConfig::turn_angle_deg, ConfigRange::OpenClosed(0, 180),
                  "TURN_LEFT / TURN_RIGHT angle");
  return keys;
}

Status ValidateDynamicsConfig(const DynamicsConfig& c, const std::string& source) {
  return DynamicsConfigKeys().Validate(c, source);
}

float WrapYaw(float yaw_rad) {
  float y = std::fmod(yaw_rad + kPi, 2 * kPi);
  if (y < 0) y += 2 * kPi;
  y -= kPi;
  return y >= kPi ? y - 2 * kPi : y;
}

AgentPose StepAgent(const NavMesh& navmesh, const AgentPose& pose, Action action, const DynamicsConfig& config,
                    bool* collided) {
  AgentPose next = pose;
  bool hit = false;
  switch (action) {
    case Action::kStop: break;
    case Action::kMoveForward: {
      const StepResult r =
          navmesh.TryStep(pose.position, pose.position + ForwardOf(pose.yaw_rad) * config.forward_step_m);
      next.position = r.position;
      hit = r.collided;
      break;
    }
    case Action::kTurnLeft:
    case Action::kTurnRight: {
      const float sign = action == Action::kTurnLeft ? 1.f : -1.f;
      next.yaw_rad = WrapYaw(pose.yaw_rad + sign * config.turn_angle_deg * kDegToRad);
      const StepResult r = navmesh.TryStep(pose.position, pose.position);
      next.position = r.position;
      hit = r.collided;
      break;
    }
  }
  if (collided) *collided = hit;
  return next;
}

}  // namespace bn
