# A tiny world that uses every feature of the format (docs/world-format.md): a corridor c1-c2-c3,
# a room behind a locked door, a key held by a person, two hierarchies.
format: multihier-world/1
name: tiny
description: A corridor, a room behind a locked door, and Ann holding its key.
domain: indoor
initial:
  robot: c1
  facts: ["(free robot)"]
vertices:
  - {id: c1, label: "West end", at: [0, 0]}
  - {id: c2, at: [3, 4]}
  - {id: c3, label: "East end", at: [6, 4]}
  - {id: door, type: door, label: "Room door", at: [6, 6], annotations: {state: locked}}
  - id: room
    label: "Ann's room"
    at: [6, 9]
    annotations:
      area: 12.5
      colours: [white, blue]
  - {id: ann, type: person, label: Ann}
  - {id: key, type: key}
edges:
  - {between: [c1, c2]}
  - {between: [c2, c3], weight: 2.5}
  - {id: d-out, between: [c3, door]}
  - {from: door, to: room}
  - {from: room, to: door, weight: 3, label: "way out", annotations: {slow: true}}
  - {from: ann, to: room, type: at, weight: 0}
  - {id: holds-key, from: ann, to: key, type: holds, weight: 0}
  - {from: key, to: door, type: opens, weight: 0}
hierarchies:
  - name: planning
    kind: planning
    levels:
      - name: L1
        groups:
          - {id: a1, members: [c1, c2]}
          - {id: a2, members: [c3, door]}
          - {id: a3, members: [room, ann, key]}
      - name: L2
        groups:
          - {id: b1, members: [a1, a2, a3]}
  - name: ann
    kind: communication
    owner: Ann
    ground_labels: {room: "my room"}
    levels:
      - name: places
        groups:
          - {id: corridor, label: "the corridor", type: corridor, members: [c1, c2, c3]}
          - {id: my-room, label: "my room", members: [door, room, ann, key],
             annotations: {floor: 1}}
