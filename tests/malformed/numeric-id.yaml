# An id YAML reads as a number.
# expect: vertices[2]: id must be a string, got a number (12); quote it
# expect-line: 13
# expect: edge 'b->12': unknown vertex '12'
# expect-line: 16
# expect-count: 2
format: multihier-world/1
name: m
initial: {robot: a}
vertices:
  - {id: a, at: [0, 0]}
  - {id: b, at: [0, 3]}
  - {id: 12, at: [4, 3]}
edges:
  - {between: [a, b]}
  - {between: [b, '12']}
