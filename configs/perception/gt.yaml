# Ground-truth semantics: the policies see the simulator's semantic sensor (the paper's "GT" columns and
# InstructNav-GT). The default; rows are identical to a config without perception.* keys.
perception:
  detector: gt
