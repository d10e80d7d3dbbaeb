# The miss half of glee_like (for factorial studies): the same recall curve, persistence and frame dropout,
# no false positives, no mask bleed. Every number is an assumption; see glee_like.yaml for the reasons.
perception:
  detector: noisy
  max_recall: 0.75
  area50_px: 2500
  area_slope: 3.0
  distance_slope_per_m: 0.5
  distance_ref_m: 3.0
  category_recall:
    - "plant: max_recall=0.6"
    - "tv_monitor: max_recall=0.6"
  miss_persistence: 0.8
  frame_dropout: 0.1
