# Two 16 m x 4.9 m rooms joined by a 1.6 m door in the 0.2 m wall between them. The
# robot starts on that wall, so the door is a gap in the followed wall. A follower that
# keeps to the wall turns right through the door (around the 0.2 m jamb: 2 outer
# corners) and laps both rooms; one that bridges the gap laps the lower room only. The
# outline is the free space of both rooms: one 80.8 m loop with 8 inner and 4 outer
# corners.
name: doorway
description: "Two rooms joined by a 1.6 m door in the followed wall; 80.8 m loop, 8 inner + 4 outer corners"
walls:
  - [[0, 0], [16, 0], [16, 4.9], [8.8, 4.9], [8.8, 5.1], [16, 5.1], [16, 10], [0, 10],
     [0, 5.1], [7.2, 5.1], [7.2, 4.9], [0, 4.9], [0, 0]]
start: {x_m: 14.0, y_m: 4.1, yaw_rad: 3.141592653589793}   # 0.8 m below the dividing wall, heading -x to the door
side: right
