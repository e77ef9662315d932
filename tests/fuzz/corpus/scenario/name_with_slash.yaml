# expect: objects[0].name: a name may hold only letters
name: name_with_slash
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: ../../etc, class: background, shape: {sphere: {radius: 1}}}
