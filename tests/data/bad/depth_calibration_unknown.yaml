# expect: depth_calibration: unknown depth calibration (known: none, regional_quadratic)
name: depth_calibration_unknown
depth_calibration: global_linear
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}}
