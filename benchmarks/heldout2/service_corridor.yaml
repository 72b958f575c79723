# Back of house: a 14 m x 12 m loading room and a 12 m x 12 m plant room joined by a
# 3 m corridor and, 6 m further north, a NARROW service corridor: 1.5 m wide for 8 m,
# 1.8 m for 8 m with a fire-door frame of 0.15 m jambs (1.5 m clear). Followed
# anticlockwise on the outer wall, so the loop runs east along the wide corridor and
# back west through the narrow one, 0.7 m from its far wall. A roller-door recess,
# pallets, a hose-reel cabinet, a pump skid 0.4 m off the wall, a boiler 1.8 m off the
# east wall (passed between) and a column 2 m off the north wall (passed between).
# Held-out world for judging wall followers (benchmarks/heldout2/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: service_corridor
description: "Two back-of-house rooms joined by a 3 m corridor and a 1.5-1.8 m service corridor with a fire-door frame"
walls:
  # outer wall: both rooms, the narrow corridor's north wall, the roller-door recess
  - [[0, 0], [42, 0], [42, 12], [30, 12], [30, 10.8],
     [22, 10.8], [22, 10.5], [14, 10.5], [14, 12], [0, 12],
     [0, 8], [-0.4, 8], [-0.4, 4], [0, 4], [0, 0]]
  # the block between the two corridors
  - [[14, 3], [30, 3], [30, 9], [14, 9], [14, 3]]
  # fire-door jambs (1.5 m clear)
  - [[25.9, 10.65], [26.1, 10.65], [26.1, 10.8], [25.9, 10.8], [25.9, 10.65]]
  - [[25.9, 9], [26.1, 9], [26.1, 9.15], [25.9, 9.15], [25.9, 9]]
  # hose-reel cabinet, pallets, boiler, pump skid
  - [[21, 0], [21.7, 0], [21.7, 0.25], [21, 0.25], [21, 0]]
  - [[3, 0.3], [4.2, 0.3], [4.2, 1.3], [3, 1.3], [3, 0.3]]
  - [[4.5, 0.3], [5.7, 0.3], [5.7, 1.3], [4.5, 1.3], [4.5, 0.3]]
  - [[37.5, 4], [40.2, 4], [40.2, 7.5], [37.5, 7.5], [37.5, 4]]
  - [[32, 0.4], [34, 0.4], [34, 1.4], [32, 1.4], [32, 0.4]]
circles:
  - {center: [36, 9.75], radius: 0.25}   # a column 2 m off the plant room's north wall
start: {x_m: 18, y_m: 0.8, yaw_deg: 0}
side: right
