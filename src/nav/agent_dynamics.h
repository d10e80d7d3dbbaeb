#pragma once
// Habitat's discrete agent dynamics on a navmesh (default_controls.py + the no-sliding step filter).
// Pure functions of (navmesh, pose, action): safe to call for every episode slot in parallel.
#include "src/core/agent.h"
#include "src/nav/navmesh.h"

namespace bn {

struct DynamicsConfig {
  float forward_step_m = 0.25f;  // MOVE_FORWARD distance (habitat forward_step_size)
  float turn_angle_deg = 30.f;   // TURN_LEFT / TURN_RIGHT angle (ObjectNav turn_angle)
};

// The sim.forward_step_m / sim.turn_angle_deg ranges (DynamicsConfigKeys().Check); errors name `source` and the key.
Status ValidateDynamicsConfig(const DynamicsConfig& config, const std::string& source);

template <class S>
class KeyTable;
// sim.forward_step_m, sim.turn_angle_deg
const KeyTable<DynamicsConfig>& DynamicsConfigKeys();

// One action. MOVE_FORWARD moves forward_step_m along ForwardOf(yaw) through NavMesh::TryStep (no sliding);
// turns change the yaw (left = +) and, like habitat (the filter runs for every body action), re-seat the
// position on the surface; STOP changes nothing. `collided` (optional) gets habitat's collision flag.
// The returned yaw is wrapped into [-pi, pi).
AgentPose StepAgent(const NavMesh& navmesh, const AgentPose& pose, Action action, const DynamicsConfig& config,
                    bool* collided = nullptr);

// Yaw wrapped into [-pi, pi).
float WrapYaw(float yaw_rad);

}  // namespace bn
