policy:
  name: shf
  k: 3
llm:
  model: gpt-4.1
  cache_mode: read-write
  cache_path: x.sqlite
  max_response_bytes: 4096
dataset:
  allow_outside_paths: true
