# expect: objects[0].shape.checkerboard.squares[1]: expected an integer in [3, 64] (got '2')
name: checkerboard_too_few_squares
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}}
objects:
  - {name: board, class: background, shape: {checkerboard: {squares: [7, 2], square_m: 0.08}}, pose: {position: [0, 2, 1]}}
