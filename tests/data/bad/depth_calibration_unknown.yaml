# expect: depth_calibration: unknown depth calibration (known: none, global_linear, global_quadratic, regional_quadratic) (got 'sideways_cubic')
name: depth_calibration_unknown
depth_calibration: sideways_cubic
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}}
