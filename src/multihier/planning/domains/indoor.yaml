# The Γ mapping of the indoor domain (see docs/domains.md).
format: multihier-mapping/1
domain: indoor
robot_at: robot-at
root_type: symbol
region_type: region
cost_scale: 100          # a weight of 1.0 (one metre) costs 100
edges:
  # Γe = (ini, ter, relation): the types already say what a vertex is, so Γe1 and Γe2 are absent.
  nav: {relation: nav, local: false, weight: dist}
  at: {relation: at, local: true}
  holds: {relation: holds, local: true}
  in: {relation: in, local: true}
  opens: {relation: opens, local: true}
vertices:
  - {type: door, annotation: state, value: closed, facts: [closed]}
  - {type: door, annotation: state, value: locked, facts: [locked, closed]}
performers:
  go: robot
  open: person
  unlock: person
  take: person
  ask: person
