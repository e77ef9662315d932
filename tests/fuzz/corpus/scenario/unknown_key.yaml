# expect: objects[0].colour: unknown key 'colour'
name: unknown_key
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: a, class: background, shape: {box: {size: [1, 1, 1]}}, colour: red}
