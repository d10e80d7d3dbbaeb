- pattern: "^Chair"
  category: chair
- pattern: "sofa|couch"
  category: sofa
  ignore_case: true
  region: 2
- {pattern: "Table.*leg", category: table}
