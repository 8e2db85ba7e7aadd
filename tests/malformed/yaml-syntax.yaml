# A flow list that is never closed.
# expect: YAML:
# expect-line: 9
# expect-count: 1
format: multihier-world/1
name: m
initial: {robot: a}
vertices: [{id: a}, {id: b}
edges: []
