# An office floor: a 2.8 m corridor across a 24 m x 14 m floor, three rooms below it and
# two above, each with a 1.4 m door; walls are 0.2 m thick. All walls are connected, so
# the free space is one region and its outline one closed polyline (counter-clockwise):
# a follower that keeps to the wall goes through every door and around every room; one
# that bridges 1.4 m gaps stays in the corridor.
name: office
description: "Corridor with 5 rooms and 1.4 m doors (walls 0.2 m thick); one 189.4 m loop through every room"
walls:
  - [[0, 0], [7.9, 0], [7.9, 4.9], [4.4, 4.9], [4.4, 5.1],            # room 1, door 1
     [11.0, 5.1], [11.0, 4.9], [8.1, 4.9], [8.1, 0], [15.9, 0],          # door 2, room 2
     [15.9, 4.9], [12.4, 4.9], [12.4, 5.1],
     [19.0, 5.1], [19.0, 4.9], [16.1, 4.9], [16.1, 0], [24, 0],          # door 3, room 3
     [24, 4.9], [20.4, 4.9], [20.4, 5.1], [24, 5.1],
     [24, 7.9], [18.4, 7.9], [18.4, 8.1], [24, 8.1], [24, 14],           # corridor end, door 5, room 5
     [12.1, 14], [12.1, 8.1], [17.0, 8.1], [17.0, 7.9],
     [6.4, 7.9], [6.4, 8.1], [11.9, 8.1], [11.9, 14], [0, 14],           # door 4, room 4
     [0, 8.1], [5.0, 8.1], [5.0, 7.9],
     [0, 7.9], [0, 5.1], [3.0, 5.1], [3.0, 4.9], [0, 4.9], [0, 0]]       # corridor end, back to room 1
start: {x_m: 6.0, y_m: 5.9, yaw_rad: 0.0}   # in the corridor, 0.8 m above its bottom wall, heading +x
side: right
