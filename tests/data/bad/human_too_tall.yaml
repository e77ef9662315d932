# expect: objects[0].shape.human.height: expected a number in [0.5, 2.5] (got '3')
name: human_too_tall
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: p, class: human, shape: {human: {height: 3, pose: open}}, pose: {position: [0, 3, 0]}}
