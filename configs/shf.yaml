# SHF, the paper's Semantic-Heuristic Frontier (§4.2, Algorithm 2), as its code runs it
# (instructnav-scrutinized: --agent llm --gt_semantics): FPE's map, scan/replan and controller, with the
# 'Explore' action map replaced by LLM votes over frontier clusters. Every key FPE reads applies here too
# (configs/fpe.yaml); see the README's SHF section for the code-vs-paper switches.
policy:
  name: shf
  k: 5                        # samples per polarity: one positive and one negative request per plan, n = k
  temperature: 1.0
  r_shf_m: 0.1                # the 'LLM' map radius around each cluster's frontier points
  cluster_eps_m: 1.0          # DBSCAN(eps=1.0, min_samples=1) over the frontier points
  rescale: code               # paper: alpha = (H + k) / 2k, A = min(1, sum); code: min-max over clusters
  parse: strict               # tolerant: also accept markdown / missing "Reasoning:" in replies
  fusion: code                # (S + A + H) / 3 clipped to [0.1, 1], obstacles masked
  controller: gt_follower
llm:
  base_url: http://127.0.0.1:8000/v1   # `batchnav serve-llm` (cooccurrence backend); e.g. https://api.openai.com/v1
  model: gpt-4.1              # cost_usd from configs/prices.yaml
  api_key_env: OPENAI_API_KEY
  max_in_flight: 64      # concurrent HTTP requests: with a batch of 32 every slot's prompts can be in flight at once
  timeout_ms: 60000
  max_retries: 5
  cache_mode: "off"
