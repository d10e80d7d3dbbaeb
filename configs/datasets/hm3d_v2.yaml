# Habitat's ObjectNav benchmark on HM3D v2 (HM3D-Semantics v0.2; episodes data/datasets/objectnav/hm3d/v2).
# Use as `--set dataset.preset=hm3d_v2` or `base: datasets/hm3d_v2.yaml` from a file in configs/.
# Source: facebookresearch/habitat-lab,
#   habitat-lab/habitat/config/benchmark/nav/objectnav/objectnav_hm3d_v2_rgbd_with_semantic.yaml
#   (dataset habitat/config/habitat/dataset/objectnav/hm3d_v2.yaml; 500 steps, turn 30 deg, RGB-D 640x480
#   hfov 79 at [0, 0.88, 0], depth 0.5-5.0, agent height 0.88 / radius 0.18, no sliding; the same values as
#   objectnav_hm3d.yaml plus a semantic sensor) with habitat/config/habitat/task/objectnav.yaml
#   (success_distance 0.1 to the goals' view points).
# Forward step 0.25 m, max climb 0.2 m, max slope 45 deg and the navmesh cell sizes are habitat's defaults
# (forward_step_size; habitat-sim NavMeshSettings; habitat-lab copies the agent's radius, height, climb and
# slope into the navmesh settings).
sim:
  max_steps: 500
  forward_step_m: 0.25
  turn_angle_deg: 30
  success_distance_m: 0.1
camera:
  width: 640
  height: 480
  hfov_deg: 79
  height_m: 0.88
  min_depth_m: 0.5
  max_depth_m: 5.0
navmesh:
  cell_size_m: 0.05
  cell_height_m: 0.2
  agent_radius_m: 0.18
  agent_height_m: 0.88
  agent_max_climb_m: 0.2
  agent_max_slope_deg: 45
