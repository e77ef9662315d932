# expect: objects[0].shape.box.size: box sizes must be positive (got [1, -2, 1])
name: negative_size
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: a, class: background, shape: {box: {size: [1, -2, 1]}}}
