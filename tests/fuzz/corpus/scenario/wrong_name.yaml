# expect: name: must match the file name 'wrong_name' (got 'other')
name: other
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
