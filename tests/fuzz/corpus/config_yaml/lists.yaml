base: [base.yaml, loop.yaml]
map:
  ignored_categories: [wall, floor]
navmesh.agent_radius_m: 0.2
