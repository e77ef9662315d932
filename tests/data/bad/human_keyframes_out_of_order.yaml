# expect: objects[0].shape.human.keyframes[1].t: keyframe times must increase strictly (got '0.5')
name: human_keyframes_out_of_order
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: p, class: human, shape: {human: {keyframes: [{t: 1, pose: open}, {t: 0.5, pose: sit}]}}, pose: {position: [0, 3, 0]}}
