# A chapel, followed on the LEFT (side: left), clockwise: a nave 14 m x 8 m ending in a
# semicircular apse of 4 m radius (the curved wall), a 2.4 m x 1.5 m side chapel recess
# in the north wall and the entrance doors in a recess in the west wall. Columns 0.6 m
# off the side walls, a candle stand 0.3 m off the apse wall and a font 0.9 m off the
# west wall in the north-west corner (all gone round); pews in the nave, the altar in
# the apse.
# Held-out world for judging wall followers (benchmarks/heldout4/README.md): frozen; do
# not tune on it, do not run it before the controller is final.
name: rotunda_chapel
description: "Left-wall chapel: a semicircular apse of 4 m radius, columns 0.6 m off the walls, a side chapel"
walls:
  # nave and apse, the side chapel recess in the north wall, the entrance recess in the west wall
  - [[0, 0], [14, 0], [14.5221, 0.0342], [15.0353, 0.1363], [15.5307, 0.3045],
     [16, 0.5359], [16.435, 0.8266], [16.8284, 1.1716], [17.1734, 1.565], [17.4641, 2],
     [17.6955, 2.4693], [17.8637, 2.9647], [17.9658, 3.4779], [18, 4], [17.9658, 4.5221],
     [17.8637, 5.0353], [17.6955, 5.5307], [17.4641, 6], [17.1734, 6.435], [16.8284, 6.8284],
     [16.435, 7.1734], [16, 7.4641], [15.5307, 7.6955], [15.0353, 7.8637], [14.5221, 7.9658],
     [14, 8], [11.4, 8], [11.4, 9.5], [9, 9.5], [9, 8],
     [0, 8], [0, 5], [-0.3, 5], [-0.3, 3], [0, 3],
     [0, 0]]
  # pews
  - [[3, 2.9], [9, 2.9], [9, 5.1], [3, 5.1], [3, 2.9]]
  # altar in the apse
  - [[14.5, 3.2], [15.3, 3.2], [15.3, 4.8], [14.5, 4.8], [14.5, 3.2]]
circles:
  - {center: [2, 0.85], radius: 0.25}   # column 0.6 m off the south wall
  - {center: [5, 0.85], radius: 0.25}   # column 0.6 m off the south wall
  - {center: [8, 0.85], radius: 0.25}   # column 0.6 m off the south wall
  - {center: [4, 7.15], radius: 0.25}   # column 0.6 m off the north wall
  - {center: [7, 7.15], radius: 0.25}   # column 0.6 m off the north wall
  - {center: [16.4749, 1.5251], radius: 0.2}   # candle stand 0.3 m off the apse wall
  - {center: [1.35, 7.1], radius: 0.45}   # font 0.9 m off the west wall
start: {x_m: 11, y_m: 0.8, yaw_deg: 180}
side: left
