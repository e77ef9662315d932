# expect: objects[0].pose.position[2]: expected a finite number (got '.inf')
name: inf_position
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: a, class: background, shape: {sphere: {radius: 1}}, pose: {position: [0, 1, .inf]}}
