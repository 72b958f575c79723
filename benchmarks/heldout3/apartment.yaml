# A small flat, followed on the LEFT (side: left), clockwise round the living room
# (6 m x 5 m): along the south wall past a TV unit, up the west wall round a bedroom
# door leaf standing open 0.85 m into the room, into the 1.7 m hall and back out of it
# (a U-turn at its front door), along a sofa 0.1 m off the north wall, and through a
# 1.8 m cased opening in a 0.2 m wall into the kitchen (4 m x 4 m, counters and a fridge
# against the walls) and back out through the same opening. The bedroom door is 0.8 m
# wide; the other rooms are closed.
# Held-out world for judging wall followers (benchmarks/heldout3/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: apartment
description: "Left-wall loop in a flat: a 1.7 m hall, a 1.8 m opening into a kitchen, an open door leaf, small rooms"
walls:
  # the flat's outer walls
  - [[-3.7, 0], [10.2, 0], [10.2, 10], [-3.7, 10], [-3.7, 0]]
  # bedroom wall with its door (0.8 m)
  - [[-0.2, 0], [0, 0], [0, 2.2], [-0.2, 2.2], [-0.2, 0]]
  - [[-0.2, 3], [0, 3], [0, 5.2], [-0.2, 5.2], [-0.2, 3]]
  # living-room north wall either side of the hall
  - [[-3.7, 5], [1.2, 5], [1.2, 5.2], [-3.7, 5.2], [-3.7, 5]]
  - [[2.9, 5], [6.2, 5], [6.2, 5.2], [2.9, 5.2], [2.9, 5]]
  # hall walls
  - [[1, 5], [1.2, 5], [1.2, 10], [1, 10], [1, 5]]
  - [[2.9, 5], [3.1, 5], [3.1, 10], [2.9, 10], [2.9, 5]]
  # wall between living room and kitchen, a 1.8 m cased opening in it
  - [[6, 0], [6.2, 0], [6.2, 1.2], [6, 1.2], [6, 0]]
  - [[6, 3], [6.2, 3], [6.2, 5.2], [6, 5.2], [6, 3]]
  # kitchen north wall
  - [[6.2, 4], [10.2, 4], [10.2, 4.2], [6.2, 4.2], [6.2, 4]]
  # bedroom door leaf standing open into the living room
  - [[0, 3], [0.85, 3], [0.85, 3.04], [0, 3.04], [0, 3]]
  # TV unit against the south wall
  - [[1.2, 0], [2.8, 0], [2.8, 0.45], [1.2, 0.45], [1.2, 0]]
  # sofa 0.1 m off the north wall
  - [[3.6, 4.1], [5.6, 4.1], [5.6, 4.9], [3.6, 4.9], [3.6, 4.1]]
  # kitchen counters and fridge
  - [[9.6, 0], [10.2, 0], [10.2, 4], [9.6, 4], [9.6, 0]]
  - [[7.5, 3.4], [9.6, 3.4], [9.6, 4], [7.5, 4], [7.5, 3.4]]
  - [[6.8, 3.3], [7.5, 3.3], [7.5, 4], [6.8, 4], [6.8, 3.3]]
start: {x_m: 4.5, y_m: 0.8, yaw_deg: 180}
side: left
