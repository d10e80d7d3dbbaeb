# USD per million tokens, standard tier (OpenAI list prices, 2025; see
# ../shared/reference/ecosystem.md §3.6). `cached_input` applies to
# usage.prompt_tokens_details.cached_tokens; it defaults to `input` when omitted.
# Keys are exact model names or globs with '*'; the exact name wins, then the longest glob.
# Cached (replayed) responses always cost 0, whatever the table says.
models:
  gpt-4.1:              {input: 2.00, cached_input: 0.50,  output: 8.00}
  gpt-4.1-2025-*:       {input: 2.00, cached_input: 0.50,  output: 8.00}
  gpt-4.1-mini:         {input: 0.40, cached_input: 0.10,  output: 1.60}
  gpt-4.1-mini-2025-*:  {input: 0.40, cached_input: 0.10,  output: 1.60}
  gpt-4.1-nano:         {input: 0.10, cached_input: 0.025, output: 0.40}
  gpt-4.1-nano-2025-*:  {input: 0.10, cached_input: 0.025, output: 0.40}
  gpt-4o:               {input: 2.50, cached_input: 1.25,  output: 10.00}
  gpt-4o-20*:           {input: 2.50, cached_input: 1.25,  output: 10.00}
  # Local servers cost nothing per token (their cost is wall time, reported separately).
  batchnav-*:           {input: 0, cached_input: 0, output: 0}
  local/*:              {input: 0, cached_input: 0, output: 0}
  llama*:               {input: 0, cached_input: 0, output: 0}
  qwen*:                {input: 0, cached_input: 0, output: 0}
  mistral*:             {input: 0, cached_input: 0, output: 0}
  gemma*:               {input: 0, cached_input: 0, output: 0}
