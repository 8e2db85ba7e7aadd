# expect: initial.facts[1]: 'holding key4' is no PDDL atom like '(holding key4)'
# expect-line: 8
# expect-count: 1
format: multihier-world/1
name: m
initial:
  robot: a
  facts: ["(open d1)", holding key4]
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [0, 3]}
  - {id: c, at: [4, 3]}
edges:
  - {between: [a, b]}
  - {between: [b, c]}
