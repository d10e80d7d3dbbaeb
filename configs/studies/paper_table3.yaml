# The paper's Tables 3-4 (§5.1 ablation): detector vs ground-truth semantics for every method on the reduced
# split (the first 10 episodes of each scene: 200 on data/proc-val), all on one mapping/planning stack. The
# detector is the GLEE-like model of configs/perception/glee_like.yaml (its numbers are assumptions: no
# detector runs here). LFG is the paper's (SHF without the trajectory value map, configs/lfg_paper.yaml);
# lfg_code is the scrutinized code's action-only variant (configs/lfg.yaml). Paired tests against FPE at the
# same perception level, plus the main effects of method and detector and their interactions.
#   batchnav serve-llm --port 8000 &
#   batchnav study --spec configs/studies/paper_table3.yaml
name: paper_table3
description: >-
  Detector (glee_like) vs GT semantics for FPE, SHF, LFG (paper: no trajectory map), the code's LFG and
  InstructNav-GT; paired against FPE, with method x detector effects.
dataset:
  episodes_per_scene: 10
arms:
  - {name: fpe, config: ../fpe.yaml}
  - {name: shf, config: ../shf.yaml}
  - {name: lfg, config: ../lfg_paper.yaml}
  - {name: lfg_code, config: ../lfg.yaml}
  - {name: instructnav_gt, config: ../instructnav_gt.yaml}
factors:
  perception: [gt, glee_like]
baseline: fpe
