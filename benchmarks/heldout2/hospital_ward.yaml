# A hospital ward: a ring corridor (3 m wide on the long sides, 2.6 m on the short
# ones) round a 38.8 m x 12 m block of rooms, followed anticlockwise on its outer wall.
# On that wall: 0.9 m deep equipment alcoves (2.4 m wide, one with a cart at the back),
# patient-room doors in 0.25 m recesses, 6 cm handrails, a bed parked 0.1 m off the
# wall, a linen cart, a wheelchair, a sanitiser and a defibrillator cabinet, a drinking
# fountain, a fire-exit recess, a 2.4 m x 5 m dead-end lift lobby (a U-turn past two
# lift-door recesses) and the nurses' station: an 8 m x 3.6 m bay whose 6 m counter
# stands 1 m from the bay's sides and 1.2 m from its back, so the followed wall steps
# 1.6 m back along the counter's front.
# Held-out world for judging wall followers (benchmarks/heldout2/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: hospital_ward
description: "Hospital ward ring corridor: alcoves, recessed doors, handrails, a parked bed, a lift lobby and a nurses' station bay"
walls:
  # outer wall: alcoves, door recesses, handrails, lift lobby, nurses' station bay
  - [[0, 0], [4, 0], [4, 0.06], [12, 0.06], [12, 0],
     [14, 0], [14, -0.9], [16.4, -0.9], [16.4, 0], [19, 0],
     [19, -0.25], [20.2, -0.25], [20.2, 0], [30, 0], [30, -0.9],
     [32.4, -0.9], [32.4, 0], [35, 0], [35, -0.25], [36.2, -0.25],
     [36.2, 0], [44, 0], [44, 7.8], [49, 7.8], [49, 8.4],
     [49.2, 8.4], [49.2, 9.6], [49, 9.6], [49, 10.2], [44, 10.2],
     [44, 18], [34, 18], [34, 18.9], [31.6, 18.9], [31.6, 18],
     [26, 18], [26, 21.6], [18, 21.6], [18, 18], [16, 18],
     [16, 17.94], [6, 17.94], [6, 18], [0, 18], [0, 11],
     [-0.3, 11], [-0.3, 9.2], [0, 9.2], [0, 0]]
  # the block of rooms the corridor runs round
  - [[2.6, 3], [41.4, 3], [41.4, 15], [2.6, 15], [2.6, 3]]
  # nurses' station counter, 1 m from the bay's sides, 1.2 m from its back
  - [[19, 19.6], [25, 19.6], [25, 20.4], [19, 20.4], [19, 19.6]]
  # a bed parked 0.1 m off the south wall
  - [[23, 0.1], [25.1, 0.1], [25.1, 1.05], [23, 1.05], [23, 0.1]]
  # a cart at the back of the second alcove
  - [[30.9, -0.85], [31.5, -0.85], [31.5, -0.3], [30.9, -0.3], [30.9, -0.85]]
  # sanitiser, defibrillator cabinet, linen cart, wheelchair, drinking fountain
  - [[40, 0], [40.3, 0], [40.3, 0.12], [40, 0.12], [40, 0]]
  - [[43.8, 13], [44, 13], [44, 13.6], [43.8, 13.6], [43.8, 13]]
  - [[38, 17.3], [39.2, 17.3], [39.2, 17.95], [38, 17.95], [38, 17.3]]
  - [[2.5, 17.25], [3.2, 17.25], [3.2, 17.9], [2.5, 17.9], [2.5, 17.25]]
  - [[0, 5], [0.35, 5], [0.35, 5.45], [0, 5.45], [0, 5]]
start: {x_m: 3, y_m: 0.8, yaw_deg: 0}
side: right
