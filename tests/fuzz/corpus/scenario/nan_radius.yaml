# expect: objects[0].shape.sphere.radius: expected a finite number (got '.nan')
name: nan_radius
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: a, class: background, shape: {sphere: {radius: .nan}}}
