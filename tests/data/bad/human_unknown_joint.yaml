# expect: objects[0].shape.human.keyframes[1].joints.l_knuckle: unknown key 'l_knuckle'
name: human_unknown_joint
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: p, class: human, shape: {human: {keyframes: [{t: 0, pose: open}, {t: 1, pose: open, joints: {l_knuckle: [0, 0, 10]}}]}}, pose: {position: [0, 3, 0]}}
