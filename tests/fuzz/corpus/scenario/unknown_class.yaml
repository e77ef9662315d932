# expect: objects[0].class: unknown class (known: background, stationary, dynamic, human) (got 'furniture')
name: unknown_class
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: a, class: furniture, shape: {sphere: {radius: 1}}}
