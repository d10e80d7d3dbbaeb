# InstructNav-GT, the paper's detector-controlled InstructNav (§5): InstructNav's Dynamic Chain-of-Navigation
# (DCoN) and multi-sourced value maps with ground-truth semantics, as the scrutinized code runs it
# (instructnav-scrutinized: --agent default --gt_semantics) on FPE's map, scan/replan and controller. Every
# key FPE reads applies here too (configs/fpe.yaml); see the README's InstructNav-GT section for the switches.
policy:
  name: instructnav_gt
  intuition: true             # the GPT-4V call with the 2x3 "Direction i" panorama (InstructNav); the
                              # scrutinized code has it commented out: false = I is zero, still (S+A+I+H)/4
  strip_spaces: true          # the code removes every space of the DCoN reply: 'Move Forward' -> 'MoveForward',
                              # which selects no action map; false keeps spaces and maps 'Move Forward' to Move_Forward
  parse: strict               # tolerant: markdown fences, JSON true/false, 'Judgment', trailing prose
  max_parse_attempts: 10      # requests per question (each a paid call); then Action/Landmark None, or a random view
  temperature: 1.0            # the code sends none; 1 is the API default
  max_tokens: 1000            # both calls, as the code
  jpeg_quality: 95            # cv2.imencode's default
  image_detail: none          # image_url.detail omitted, as the code (low = 85 image tokens on tile models)
  fusion: code                # (S + A + I + H) / 4 clipped to [0.1, 1], obstacles masked; paper: the sum, masked
  semantic_radius_m: 1.5      # S of the DCoN's Landmark in a normal plan
  approach_radius_m: 0.1      # S of the Landmark when Flag is True (the approach)
  controller: gt_follower     # privileged (GT navmesh), as every version of the code
map:
  # The DCoN prompt lists every entity's class, so the memory keeps every (non-ignored) class.
  track_target_only: false
llm:
  base_url: http://127.0.0.1:8000/v1   # `batchnav serve-llm` (cooccurrence backend); e.g. https://api.openai.com/v1
  model: gpt-4.1              # one model for text and vision, as the scrutinized code; cost_usd from configs/prices.yaml
  api_key_env: OPENAI_API_KEY
  max_in_flight: 64      # concurrent HTTP requests: with a batch of 32 every slot's prompts can be in flight at once
  timeout_ms: 60000
  max_retries: 5
  cache_mode: "off"
