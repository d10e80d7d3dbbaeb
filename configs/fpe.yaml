# FPE, the paper's Frontier Proximity Explorer (§4.1, Algorithm 1), as its code runs it
# (instructnav-scrutinized: --agent frontier --gt_semantics). Defaults follow the code; where the paper's
# text differs the other choice is a switch (see the notes at each key and the README's FPE section).
policy:
  name: fpe
  frontier: code              # paper: explored/unknown boundary instead of the navigable blobs' outer contour
  normalization: code         # paper: d / max d instead of (d - min) / (max - min + 1e-6)
  fusion: code                # paper: V = A + H (no /3, no clip) instead of (S + A + H) / 3 clipped to [0.1, 1]
  r_fpe_m: 0.2
  obstacle_clearance_m: 0.25
  scan_turns: 12              # 12 right turns before the first plan; every replan turns 13 times
  replan_distance_m: 3.0
  controller: gt_follower     # privileged (GT navmesh); `map` follows A* on the agent's own map instead
map:
  resolution_m: 0.05
  grid_resolution_m: 0.2
  # FPE only ever looks at goal-class objects, so remembering just those (the seed's --track_target_only)
  # changes nothing but the time the map stage takes.
  track_target_only: true
