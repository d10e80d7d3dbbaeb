# LFG as the paper describes it (§5.1, Tables 3-4): SHF's pipeline without the trajectory value map
# ("removing the Trajectory Value Map ... and replacing the action value map with the LFG-style vote-based
# frontier scores"), i.e. V = (S + A) / 3 clipped and masked, A = the LLM votes. configs/lfg.yaml is the
# code's LFG instead (V = A alone: no clip, no mask, no semantic or trajectory map).
base: shf.yaml
policy:
  value_maps:
    trajectory: false
