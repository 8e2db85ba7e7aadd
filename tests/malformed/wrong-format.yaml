# expect: format: expected 'multihier-world/1', got 'multihier-world/2'
# expect-line: 4
# expect-count: 1
format: multihier-world/2
name: m
initial: {robot: a}
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [0, 3]}
  - {id: c, at: [4, 3]}
edges:
  - {between: [a, b]}
  - {between: [b, c]}
