# expect: frames: expected an integer in [1, 10000000] (got '0')
name: zero_frames
frames: 0
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
