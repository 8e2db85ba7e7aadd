# The office environment of Sec. III-B (Figs. 5-7): a ring of two corridors round a block of
# offices. The Hall lies in the south middle; the West Corridor leaves it westwards, turns north
# past Room 2 and Room 1 and ends at Sam's Office door A; the East Corridor leaves it eastwards
# past Room 3, turns at its corner and runs north past Room 4 to Sam's Office door B. Sam's Office
# (north) has two entrances, A (west) and B (east), and inner doors to the adjoining Rooms 1 and 4.
# Ids and labels of the ground places named in the paper are the paper's; the rest are
# reconstructed (see docs/worlds.md). Doors are distinctive places in front of them: this office
# has no door that can be closed or locked.
format: multihier-world/1
name: office
description: >-
  Sec. III-B of the paper: a mail clerk at the Hall sends the servant robot to Sam's office.
  Two hierarchies over one ground level of distinctive places: the planning hierarchy (a, b, c
  symbols of Fig. 6) and the employee's communication hierarchy (rooms and corridors, the
  West / Middle / East parts of the building, the Office).
domain: indoor
initial:
  robot: h1

vertices:
  # Hall (south middle)
  - {id: h3, label: "Building entrance", at: [0.0, -3.0]}
  - {id: h1, label: "Hall's desk", at: [0.0, 0.0]}
  - {id: h2, label: "Hall's door", at: [0.0, 3.0]}
  # East Corridor: eastwards from the Hall, north from its corner
  - {id: ec1, label: "Hall connection to the East Corridor", at: [3.0, 5.0]}
  - {id: ec2, label: "Room3's door", at: [9.0, 5.0]}
  - {id: ec3, label: "Corner of the East Corridor", at: [15.0, 5.0]}
  - {id: ec4, label: "Room4's door", at: [15.0, 11.0]}
  - {id: ec5, label: "Sam's Office door B", at: [15.0, 17.0]}
  # West Corridor: westwards from the Hall, north from its corner
  - {id: wc1, label: "Hall connection to the West Corridor", at: [-3.0, 5.0]}
  - {id: wc2, label: "Room2's door", at: [-9.0, 5.0]}
  - {id: wc3, label: "Corner of the West Corridor", at: [-15.0, 5.0]}
  - {id: wc4, label: "Room1's door", at: [-15.0, 11.0]}
  - {id: wc5, label: "Sam's Office door A", at: [-15.0, 17.0]}
  # Rooms 1-4 (Rooms 2 and 3 south of the corridor, Rooms 1 and 4 inside the ring)
  - {id: r1, label: "Room1's desk", at: [-9.0, 11.0]}
  - {id: r2, label: "Room2's desk", at: [-9.0, 1.0]}
  - {id: r3, label: "Room3's desk", at: [9.0, 1.0]}
  - {id: r4, label: "Room4's desk", at: [9.0, 11.0]}
  # Sam's Office (north)
  - {id: l1, label: "Sam's Office Entrance A", at: [-11.0, 17.0]}
  - {id: l3, label: "Sam's desk", at: [4.0, 18.0]}
  # "go to Sam's Office" means its Entrance B, as in the text (goal: the place one goes to)
  - {id: l2, label: "Sam's Office Entrance B", at: [11.0, 17.0], annotations: {goal: true}}

edges:
  # Hall
  - {between: [h3, h1]}
  - {between: [h1, h2]}
  - {between: [h2, ec1]}
  - {between: [h2, wc1]}
  # East Corridor and the rooms off it
  - {between: [ec1, ec2]}
  - {between: [ec2, ec3]}
  - {between: [ec3, ec4]}
  - {between: [ec4, ec5]}
  - {between: [ec5, l2]}
  - {between: [ec2, r3]}
  - {between: [ec4, r4]}
  # West Corridor and the rooms off it
  - {between: [wc1, wc2]}
  - {between: [wc2, wc3]}
  - {between: [wc3, wc4]}
  - {between: [wc4, wc5]}
  - {between: [wc5, l1]}
  - {between: [wc2, r2]}
  - {between: [wc4, r1]}
  # Sam's Office, and its inner doors to the adjoining Rooms 1 and 4
  - {between: [l1, l3]}
  - {between: [l3, l2]}
  - {between: [r1, l1], label: "inner door between Room 1 and Sam's Office"}
  - {between: [r4, l3], label: "inner door between Room 4 and Sam's Office"}

hierarchies:
  # The planning hierarchy of Fig. 6 (left branch). L2 and L3 are the paper's b and c symbols.
  - name: planning
    kind: planning
    levels:
      - name: L1
        groups:
          - {id: a1, members: [h3, h1]}
          - {id: a2, members: [h2, ec1, wc1]}
          - {id: a3, members: [ec2]}
          - {id: a4, members: [r3]}
          - {id: a5, members: [ec3, ec4]}
          - {id: a6, members: [ec5, l2]}
          - {id: a7, members: [wc2, r2]}
          - {id: a8, members: [wc3, wc4, wc5]}
          - {id: a9, members: [r1, l1]}
          - {id: a10, members: [l3, r4]}
      - name: L2
        groups:
          - {id: b1, members: [a1, a2]}
          - {id: b2, members: [a3, a4]}
          - {id: b3, members: [a5, a6]}
          - {id: b4, members: [a7, a8]}
          - {id: b5, members: [a9, a10]}
      - name: L3
        groups:
          - {id: c1, members: [b1, b2]}
          - {id: c2, members: [b3, b4, b5]}

  # The employee's (the mail clerk's) communication hierarchy of Fig. 5 and Fig. 6 (right).
  - name: employee
    kind: communication
    owner: employee
    levels:
      - name: L1
        groups:
          - {id: hall, label: "Hall", members: [h3, h1, h2]}
          - {id: east-corridor, label: "East Corridor", members: [ec1, ec2, ec3, ec4, ec5]}
          - {id: west-corridor, label: "West Corridor", members: [wc1, wc2, wc3, wc4, wc5]}
          - {id: room1, label: "Room 1", members: [r1]}
          - {id: room2, label: "Room 2", members: [r2]}
          - {id: room3, label: "Room 3", members: [r3]}
          - {id: room4, label: "Room 4", members: [r4]}
          - {id: sams-office, label: "Sam's Office", members: [l1, l3, l2]}
      - name: L2
        groups:
          - {id: west, label: "West", members: [west-corridor, room1, room2]}
          - {id: middle, label: "Middle", members: [hall, sams-office]}
          - {id: east, label: "East", members: [east-corridor, room3, room4]}
      - name: L3
        groups:
          - {id: office, label: "Office", members: [west, middle, east]}
