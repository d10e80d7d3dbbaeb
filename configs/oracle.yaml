# Ground-truth upper bound: habitat's greedy geodesic follower to the nearest goal view point, STOP inside the
# success radius. Privileged (uses the navmesh and the goal positions); validates datasets, dynamics and metrics.
policy:
  name: oracle
