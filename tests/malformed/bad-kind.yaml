# expect: hierarchy 'planning': kind must be 'planning' or 'communication', got a string 'plan'
# expect-line: 16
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
hierarchies:
  - name: planning
    kind: plan
    levels:
      - name: L1
        groups:
          - {id: x, members: [a, b]}
          - {id: y, members: [c]}
