# expect: objects[1].name: duplicate name, also used by objects[0] (got 'a')
name: duplicate_names
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: a, class: background, shape: {sphere: {radius: 1}}}
  - {name: a, class: background, shape: {sphere: {radius: 1}}}
