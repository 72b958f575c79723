# A data-centre hall, 18 m x 10 m, with a block of racks in the middle, followed on the
# LEFT (side: left), anticlockwise round the rack block: its faces are outer corners,
# a stretch of deeper racks stands 0.1 m proud, the contained aisles' end doors sit in
# 0.15 m recesses and a PDU cabinet stands 0.3 m out of one end. A gas cylinder 0.3 m
# off the south face and a cabinet 0.8 m off the north face (both gone round). Cooling
# units and battery cabinets against the hall walls; the north-east corner of the hall is
# cut at 45 degrees. Every aisle round the block is 1.7 m or wider.
# Held-out world for judging wall followers (benchmarks/heldout4/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: server_hall
description: "Left-wall loop round a block of racks: proud racks, door recesses, a PDU cabinet, a gas cylinder"
walls:
  # the hall, its north-east corner cut at 45 degrees
  - [[0, 0], [18, 0], [18, 8.5], [16.5, 10], [0, 10],
     [0, 0]]
  # the rack block: deeper racks 0.1 m proud, end doors in 0.15 m recesses, a PDU cabinet
  - [[4, 3.2], [7, 3.2], [7, 3.1], [9, 3.1], [9, 3.2],
     [14, 3.2], [14, 4.1], [13.85, 4.1], [13.85, 5.9], [14, 5.9],
     [14, 6], [14.3, 6], [14.3, 6.8], [4, 6.8], [4, 5.9],
     [3.85, 5.9], [3.85, 4.1], [4, 4.1], [4, 3.2]]
  # cooling units against the south and west walls
  - [[2, 0], [5, 0], [5, 0.9], [2, 0.9], [2, 0]]
  - [[11, 0], [14, 0], [14, 0.9], [11, 0.9], [11, 0]]
  - [[0, 4], [0.9, 4], [0.9, 6], [0, 6], [0, 4]]
  # battery cabinets against the north wall
  - [[11, 9.2], [14, 9.2], [14, 10], [11, 10], [11, 9.2]]
  # cabinet 0.8 m off the north face of the racks
  - [[8, 7.6], [8.6, 7.6], [8.6, 8.2], [8, 8.2], [8, 7.6]]
circles:
  - {center: [10.5, 2.75], radius: 0.15}   # gas cylinder 0.3 m off the south face of the racks
start: {x_m: 5.5, y_m: 2.4, yaw_deg: 0}
side: left
