# expect: domain: mapping must be a string, got a list
# expect-line: 7
# expect-count: 1
format: multihier-world/1
name: m
initial: {robot: a}
domain: {pddl: domain.pddl, mapping: [gamma.yaml]}
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [0, 3]}
  - {id: c, at: [4, 3]}
edges:
  - {between: [a, b]}
  - {between: [b, c]}
