# One vertex mapping names its label twice.
# expect: vertex 'c': duplicate key 'label'
# expect-line: 11
# expect-count: 1
format: multihier-world/1
name: m
initial: {robot: a}
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [0, 3]}
  - {id: c, label: one, label: two}
edges:
  - {between: [a, b]}
  - {between: [b, c]}
