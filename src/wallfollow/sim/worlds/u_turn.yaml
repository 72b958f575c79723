# Two 4 m corridors joined by a 4 m wide turn around the free end of a 0.2 m thick
# dividing wall. Followed on the right the robot turns 180 degrees around the divider's
# end (2 outer corners 0.2 m apart). The outline below is the free space, so the loop
# is one closed polyline: 64.4 m, 6 inner and 2 outer corners.
# (With 2.9 m corridors the paper's DVW at 1 m/s swings too wide after the hairpin and
# stalls against the far wall; 4 m leaves room for that swing.)
name: u_turn
description: "Hairpin: two 4 m corridors around the end of a 10 m x 0.2 m divider; 64.4 m loop, 6 inner + 2 outer corners"
walls:
  - [[0, 0], [14, 0], [14, 8.2], [0, 8.2], [0, 4.2], [10, 4.2], [10, 4.0], [0, 4.0], [0, 0]]
start: {x_m: 2.0, y_m: 5.0, yaw_rad: 0.0}   # 0.8 m above the divider, heading toward its free end
side: right
