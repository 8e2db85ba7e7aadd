# The second entry makes a->b again (and b->a).
# expect: edge 'a->b': duplicate edge id (first on line 13)
# expect-line: 15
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
  - {from: a, to: b, weight: 7}
