# The document is a list, not a mapping.
# expect: world: a world file must hold a mapping, got a list
# expect-line: 5
# expect-count: 1
- format: multihier-world/1
- name: m
