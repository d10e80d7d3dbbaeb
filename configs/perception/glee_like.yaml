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
#   false positives: 0.3 % of visible objects per frame and 0.25 % of visible walls/floors/ceilings (the
#     "near-image-wide false positives on stylized surfaces"), both persistent (0.8), regions of at least
#     2500 px (GLEE's own area filter), labelled as a goal-like category from the table below (uniform over
#     the six HM3D goal classes, plus plausible object confusions).
#   The two false-positive rates are CALIBRATED, not derived: the paper's GLEE costs FPE 17.5 SR points on
#     HM3D (59.0 -> 41.5, Table 3), so they were lowered until FPE lost about as much on data/proc-val. On
#     the first 3 episodes of each scene (60; FPE, GT SR 85.0) the rates 4 % / 3 % (this file before the
#     calibration) cost 48.3 points, 1 % / 0.75 % 33.3, 0.5 % / 0.4 % 23.3, 0.3 % / 0.25 % 18.3 and
#     0.2 % / 0.15 % 16.7; the misses alone (miss_only.yaml) cost none. With the rates this low most of the
#     loss is bad stops, not stops at a made-up goal. README "Studies" has the whole-split numbers.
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
