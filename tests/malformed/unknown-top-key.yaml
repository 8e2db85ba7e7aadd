# expect: world: unknown key 'edgse' (did you mean 'edges'?)
# expect-line: 11
# expect-count: 1
format: multihier-world/1
name: m
initial: {robot: a}
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [0, 3]}
  - {id: c, at: [4, 3]}
edgse:
  - {between: [a, b]}
  - {between: [b, c]}
