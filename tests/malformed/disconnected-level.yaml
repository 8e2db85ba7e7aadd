# c is joined to nothing: the ground and level L1 fall apart.
# expect: ground level: level 0 is not connected: c cannot be reached from 'a'
# expect-line: 10
# expect: hierarchy 'planning' level 'L1': level 1 is not connected: y cannot be reached from 'x'
# expect-line: 20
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
hierarchies:
  - name: planning
    kind: planning
    levels:
      - name: L1
        groups:
          - {id: x, members: [a, b]}
          - {id: y, members: [c]}
