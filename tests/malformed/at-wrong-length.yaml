# expect: vertex 'c': at must have 2 or 3 numbers, got 4
# expect-line: 10
# expect-count: 1
format: multihier-world/1
name: m
initial: {robot: a}
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [0, 3]}
  - {id: c, at: [4, 3, 1, 0]}
edges:
  - {between: [a, b]}
  - {between: [b, c]}
