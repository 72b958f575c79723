# A free-standing 6 m x 4 m box in an 18 m x 14 m room, at least 5 m from every room
# wall. Followed on the right the robot circles the box clockwise: 20 m of wall, outer
# corners only (4).
name: pillar
description: "A 6 m x 4 m box to circle in an 18 m x 14 m room; 20 m loop, 4 outer corners"
walls:
  - [[0, 0], [18, 0], [18, 14], [0, 14], [0, 0]]
  - [[6, 5], [12, 5], [12, 9], [6, 9], [6, 5]]
start: {x_m: 9.0, y_m: 4.2, yaw_rad: 3.141592653589793}   # 0.8 m below the box, heading -x
side: right
