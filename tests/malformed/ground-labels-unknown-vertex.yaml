# expect: hierarchy 'planning': ground_labels: unknown vertex 'd'
# expect-line: 18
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
    kind: communication
    owner: sam
    ground_labels: {a: my desk, d: the door}
    levels:
      - name: L1
        groups:
          - {id: x, members: [a, b]}
          - {id: y, members: [c]}
