# One level of a parking garage, 56 m x 34 m, followed anticlockwise on its outer wall.
# Square 0.6 m pillars stand 0.4 m off the south wall (the robot goes round each, seeing
# through the gap behind it) and 2 m off the east wall (the robot passes between wall
# and pillars); round 0.35 m pillars stand 1 m off the west wall; 0.8 m x 0.5 m
# pilasters on the north wall; a 5 m x 4 m stair core in the north-west corner, a
# 45-degree chamfer in the south-west corner, and a 6 m x 8 m entry lane off the south
# wall (a U-turn round a ticket booth island). Two rows of pillars in the middle.
# Held-out world for judging wall followers (benchmarks/heldout2/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: parking_garage
description: "Parking level 56 m x 34 m: pillars 0.4 m and 2 m off the wall, pilasters, a stair core and an entry lane"
walls:
  # outer wall: entry lane, north pilasters, stair core, chamfer
  - [[3, 0], [20, 0], [20, -8], [26, -8], [26, 0],
     [56, 0], [56, 34], [48.4, 34], [48.4, 33.5], [47.6, 33.5],
     [47.6, 34], [40.4, 34], [40.4, 33.5], [39.6, 33.5], [39.6, 34],
     [32.4, 34], [32.4, 33.5], [31.6, 33.5], [31.6, 34], [24.4, 34],
     [24.4, 33.5], [23.6, 33.5], [23.6, 34], [16.4, 34], [16.4, 33.5],
     [15.6, 33.5], [15.6, 34], [8.4, 34], [8.4, 33.5], [7.6, 33.5],
     [7.6, 34], [5, 34], [5, 30], [0, 30], [0, 3],
     [3, 0]]
  # pillars 0.4 m off the south wall
  - [[7.7, 0.4], [8.3, 0.4], [8.3, 1], [7.7, 1], [7.7, 0.4]]
  - [[13.7, 0.4], [14.3, 0.4], [14.3, 1], [13.7, 1], [13.7, 0.4]]
  - [[31.7, 0.4], [32.3, 0.4], [32.3, 1], [31.7, 1], [31.7, 0.4]]
  - [[39.7, 0.4], [40.3, 0.4], [40.3, 1], [39.7, 1], [39.7, 0.4]]
  - [[47.7, 0.4], [48.3, 0.4], [48.3, 1], [47.7, 1], [47.7, 0.4]]
  # pillars 2 m off the east wall
  - [[53.4, 5.7], [54, 5.7], [54, 6.3], [53.4, 6.3], [53.4, 5.7]]
  - [[53.4, 13.7], [54, 13.7], [54, 14.3], [53.4, 14.3], [53.4, 13.7]]
  - [[53.4, 21.7], [54, 21.7], [54, 22.3], [53.4, 22.3], [53.4, 21.7]]
  - [[53.4, 29.7], [54, 29.7], [54, 30.3], [53.4, 30.3], [53.4, 29.7]]
  # ticket booth island in the entry lane
  - [[22.4, -5.5], [23.6, -5.5], [23.6, -2.5], [22.4, -2.5], [22.4, -5.5]]
  # two rows of pillars in the middle
  - [[9.7, 10.7], [10.3, 10.7], [10.3, 11.3], [9.7, 11.3], [9.7, 10.7]]
  - [[17.7, 10.7], [18.3, 10.7], [18.3, 11.3], [17.7, 11.3], [17.7, 10.7]]
  - [[25.7, 10.7], [26.3, 10.7], [26.3, 11.3], [25.7, 11.3], [25.7, 10.7]]
  - [[33.7, 10.7], [34.3, 10.7], [34.3, 11.3], [33.7, 11.3], [33.7, 10.7]]
  - [[41.7, 10.7], [42.3, 10.7], [42.3, 11.3], [41.7, 11.3], [41.7, 10.7]]
  - [[9.7, 22.7], [10.3, 22.7], [10.3, 23.3], [9.7, 23.3], [9.7, 22.7]]
  - [[17.7, 22.7], [18.3, 22.7], [18.3, 23.3], [17.7, 23.3], [17.7, 22.7]]
  - [[25.7, 22.7], [26.3, 22.7], [26.3, 23.3], [25.7, 23.3], [25.7, 22.7]]
  - [[33.7, 22.7], [34.3, 22.7], [34.3, 23.3], [33.7, 23.3], [33.7, 22.7]]
  - [[41.7, 22.7], [42.3, 22.7], [42.3, 23.3], [41.7, 23.3], [41.7, 22.7]]
circles:
  - {center: [1.35, 24], radius: 0.35}   # round pillars 1 m off the west wall
  - {center: [1.35, 16], radius: 0.35}
  - {center: [1.35, 8], radius: 0.35}
start: {x_m: 5, y_m: 0.8, yaw_deg: 0}
side: right
