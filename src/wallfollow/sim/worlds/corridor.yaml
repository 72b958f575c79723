# A long straight corridor closed at both ends. Followed on the right the robot runs
# 30 m along one side, turns through the 3 m end (two inner corners 3 m apart), and
# comes back along the other side: 66 m of wall, 4 inner corners.
name: corridor
description: "30 m x 3 m corridor closed at both ends; 66 m loop, 4 inner corners"
walls:
  - [[0, 0], [30, 0], [30, 3], [0, 3], [0, 0]]
start: {x_m: 2.0, y_m: 0.8, yaw_rad: 0.0}
side: right
