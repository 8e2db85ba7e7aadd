# A group of L2 takes the id of a group of L1; another takes a ground vertex's id.
# expect: hierarchy 'planning' level 'L2' group 'x': id 'x' is already a symbol of level 'L1' of this hierarchy
# expect-line: 27
# expect: hierarchy 'planning' level 'L2' group 'a': id 'a' is already a symbol of level 'ground' of this hierarchy
# expect-line: 28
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
          - {id: y, members: [c]}
      - name: L2
        groups:
          - {id: x, members: [x]}
          - {id: a, members: [y]}
