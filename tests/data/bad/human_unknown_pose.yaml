# expect: objects[0].shape.human.pose: unknown pose (known: open, stand, fold_arms, sit, wave) (got 'dance')
name: human_unknown_pose
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: p, class: human, shape: {human: {pose: dance}}, pose: {position: [0, 3, 0]}}
