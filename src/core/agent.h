#pragma once
// The agent's action space and pose, shared by the simulator, the navmesh dynamics and the renderer.
#include <cstdint>

#include "src/core/vec.h"

namespace bn {

// Habitat ObjectNav v1 action ids.
enum class Action : int32_t { kStop = 0, kMoveForward = 1, kTurnLeft = 2, kTurnRight = 3 };
constexpr int kNumActions = 4;

// Habitat convention: yaw 0 faces -z, positive yaw turns left (counter-clockwise seen from +y).
struct AgentPose {
  Vec3f position;     // agent base on the navmesh, world frame, metres
  float yaw_rad = 0;  // heading about +y
};

// Unit forward direction of a yaw: (-sin t, 0, -cos t).
inline Vec3f ForwardOf(float yaw_rad) { return {-std::sin(yaw_rad), 0.f, -std::cos(yaw_rad)}; }

}  // namespace bn
