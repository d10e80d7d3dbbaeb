# Lower bound: uniform random actions (STOP included) from a counter-based stream keyed by (seed, episode, step).
policy:
  name: random
