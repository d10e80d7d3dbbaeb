# The false-positive half of glee_like (for factorial studies): perfect recall, the same false-positive
# rates, persistence, confusion table and mask bleed. Every number is an assumption; see glee_like.yaml.
perception:
  detector: noisy
  fp_object_rate: 0.003
  fp_surface_rate: 0.0025
  fp_persistence: 0.8
  fp_min_area_px: 2500
  surface_categories: [wall, floor, ceiling]
  confusion:
    - "*: chair=1, sofa=1, bed=1, plant=1, toilet=1, tv_monitor=1"
    - "sofa: chair=3, bed=1"
    - "chair: sofa=2, stool=1"
    - "picture: tv_monitor=3, window=1"
    - "cabinet: tv_monitor=1, counter=1"
  mask_radius_px: 2
