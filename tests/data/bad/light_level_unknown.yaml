# expect: light_level: expected high, normal, low or a factor in [0.01, 10] (got 'dusk')
name: light_level_unknown
light_level: dusk
sensors:
  - {name: k0, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
