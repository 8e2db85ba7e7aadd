# expect: initial.robot: unknown vertex 'hal'
# expect-line: 6
# expect-count: 1
format: multihier-world/1
name: m
initial: {robot: hal}
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [0, 3]}
  - {id: c, at: [4, 3]}
edges:
  - {between: [a, b]}
  - {between: [b, c]}
