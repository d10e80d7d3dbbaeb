# The paper's Table 6 (Appendix B.2): the SHF vote budget k in {1, 3, 5} under ground-truth semantics on
# the reduced split. API cost scales with k; the paper found k = 1 slightly better on its subsets. Paired
# tests against the paper's default k = 5.
#   batchnav serve-llm --port 8000 &
#   batchnav study --spec configs/studies/paper_table6.yaml
name: paper_table6
description: SHF vote budget k = 1, 3, 5 (GT semantics), paired against k = 5.
dataset:
  episodes_per_scene: 10
arms:
  - {name: shf_k1, config: ../shf.yaml, set: [policy.k=1]}
  - {name: shf_k3, config: ../shf.yaml, set: [policy.k=3]}
  - {name: shf_k5, config: ../shf.yaml, set: [policy.k=5]}
baseline: shf_k5
