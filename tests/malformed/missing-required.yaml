# Neither name nor initial.
# expect: world: missing required key 'name'
# expect-line: 7
# expect: world: missing required key 'initial'
# expect-line: 7
# expect-count: 2
format: multihier-world/1
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [0, 3]}
  - {id: c, at: [4, 3]}
edges:
  - {between: [a, b]}
  - {between: [b, c]}
