# expect: edge 'a->c': give either between or from/to, not both
# expect-line: 14
# expect-count: 1
format: multihier-world/1
name: m
initial: {robot: a}
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [0, 3]}
  - {id: c, at: [4, 3]}
edges:
  - {between: [a, b]}
  - {between: [b, c]}
  - {between: [a, c], from: a}
