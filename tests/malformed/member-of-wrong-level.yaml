# expect: hierarchy 'planning' level 'L2' group 'top': member 'c' is a symbol of level 'ground', not of the level below ('L1')
# expect-line: 24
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
    kind: planning
    levels:
      - name: L1
        groups:
          - {id: x, members: [a, b]}
          - {id: y, members: [c]}
      - name: L2
        groups:
          - {id: top, members: [x, y, c]}
