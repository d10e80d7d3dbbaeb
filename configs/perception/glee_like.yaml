# A GLEE-like open-vocabulary detector (paper Tables 3-4 "GLEE" columns, Appendix A). No detector runs here:
# every number below is an ASSUMPTION chosen to reproduce the failure modes the paper describes, not a
# measurement of GLEE. Units: pixels at the sensor's 640x480.
#
#   recall: the seed filters GLEE masks at area > 2500 px and score > 0.25 (seed-code-facts §4), so
#     area50_px = 2500 with a steep slope (3 per e-fold: ~11 % recall at 1250 px, ~89 % at 5000 px);
#     max_recall 0.75 is the assumed share of large instances that clear the score threshold;
#     recall falls with depth beyond 3 m (0.5 logit per metre; a guess for small-at-distance objects).
#   plant and tv_monitor get lower plateaus (0.6): thin and reflective classes, and the seed translates
#     them to GLEE names (potted_plant, television_set) that match less often; assumption.
#   misses persist (autocorrelation 0.8: a miss run on a 0.75-recall instance lasts ~ 1/(0.75*0.2) ≈ 7
#     frames), and 10 % of frames have no detections at all ("no detections under indoor lighting/texture").
#   false positives: 4 % of visible objects per frame and 3 % of visible walls/floors/ceilings (the
#     "near-image-wide false positives on stylized surfaces"), both persistent (0.8), regions of at least
#     2500 px (GLEE's own area filter), labelled as a goal-like category from the table below (uniform over
#     the six HM3D goal classes, plus plausible object confusions).
#   masks bleed 2 px into their surroundings.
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
  fp_object_rate: 0.04
  fp_surface_rate: 0.03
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
