# expect: objects[0].shape.checkerboard.squares: expected [cols, rows]
name: checkerboard_squares_not_a_pair
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}}
objects:
  - {name: board, class: background, shape: {checkerboard: {squares: 7, square_m: 0.08}}, pose: {position: [0, 2, 1]}}
