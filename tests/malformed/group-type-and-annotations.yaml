# expect: hierarchy 'planning' level 'L1' group 'y': type must not be empty
# expect-line: 23
# expect: hierarchy 'planning' level 'L1' group 'y': annotations must be a mapping, got a list
# expect-line: 23
# expect-count: 2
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
hierarchies:
  - name: planning
    kind: planning
    levels:
      - name: L1
        groups:
          - {id: x, members: [a, b]}
          - {id: y, type: '', annotations: [1], members: [c]}
