# Independent problems all over one file: every one is reported.
# expect: initial.robot: unknown vertex 'q'
# expect-line: 17
# expect: vertex 'b': at must hold finite numbers, got a string 'x'
# expect-line: 20
# expect: edge 'a->zz': unknown vertex 'zz'
# expect-line: 25
# expect: hierarchy 'planning' level 'L1' group 'y': member 'c' is listed twice
# expect-line: 33
# expect: hierarchy 'sam': a communication hierarchy needs an owner (the person it belongs to)
# expect-line: 34
# expect: world: unknown key 'extra'
# expect-line: 35
# expect-count: 6
format: multihier-world/1
name: m
initial: {robot: q}
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [0, x]}
  - {id: c, at: [4, 3]}
edges:
  - {between: [a, b]}
  - {between: [b, c]}
  - {from: a, to: zz}
hierarchies:
  - name: planning
    kind: planning
    levels:
      - name: L1
        groups:
          - {id: x, members: [a, b]}
          - {id: y, members: [c, c]}
  - {name: sam, kind: communication}
extra: 1
