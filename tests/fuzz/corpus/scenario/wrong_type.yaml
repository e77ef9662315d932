# expect: objects[0].shape.box.size: expected a list of 3 numbers (got 'big')
name: wrong_type
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: a, class: background, shape: {box: {size: big}}}
