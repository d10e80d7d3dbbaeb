# The paper's Table 1/2 comparison on ground-truth semantics: FPE, SHF, InstructNav-GT and the LFG variant,
# with the oracle (upper bound) and random (lower bound), on the reduced split (the first 10 episodes of
# each scene: 200 on data/proc-val). The LLM policies talk to llm.base_url (default: `batchnav serve-llm`
# on port 8000).
#   batchnav serve-llm --port 8000 &
#   batchnav study --spec configs/studies/paper_table1.yaml
name: paper_table1
description: >-
  Table 1/2 on GT semantics: FPE vs SHF, InstructNav-GT and LFG (the code's action-only variant), oracle and
  random for scale; SR/SPL/SoftSPL/ASPL with 95 % intervals, cost and runtime, paired tests against FPE.
dataset:
  episodes_per_scene: 10
arms:
  - {name: fpe, config: ../fpe.yaml}
  - {name: shf, config: ../shf.yaml}
  - {name: instructnav_gt, config: ../instructnav_gt.yaml}
  - {name: lfg, config: ../lfg.yaml}
  - {name: oracle, config: ../oracle.yaml}
  - {name: random, config: ../random.yaml}
baseline: fpe
