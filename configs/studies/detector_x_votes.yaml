# A 2x2 factorial (the paper's §6 recommendation): detector noise (GT semantics vs the GLEE-like model of
# configs/perception/glee_like.yaml) x LLM votes (off: FPE's frontier-proximity map; on: SHF's LFG-style
# votes, everything else equal). The report gives both main effects and their interaction with intervals,
# i.e. whether language helps more (or less) when perception is noisy.
#   batchnav serve-llm --port 8000 &
#   batchnav study --spec configs/studies/detector_x_votes.yaml
name: detector_x_votes
description: >-
  Detector noise (gt vs glee_like) x LLM frontier votes (FPE = off, SHF = on): main effects and interaction.
dataset:
  episodes_per_scene: 10
arms:
  - {name: votes_off, config: ../fpe.yaml}
  - {name: votes_on, config: ../shf.yaml}
factors:
  perception: [gt, glee_like]
baseline: votes_off
