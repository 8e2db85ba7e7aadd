# Nothing but comments: no YAML document at all.
# expect: world file: is empty (no YAML document)
# expect-line: 1
# expect-count: 1
