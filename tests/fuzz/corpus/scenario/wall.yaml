name: wall
description: One fronto-parallel wall 2 m in front of the sensor.
seed: 1
frames: 3
sensors:
  - name: k0
    noise: ideal
    pose: {position: [0, 0, 1.0], look_at: [0, 3, 1.0]}
objects:
  - name: wall
    class: background
    shape: {box: {size: [8, 0.1, 6]}}
    pose: {position: [0, 2.05, 1.0]}      # front face at y = 2.0: depth 2000 mm
    material: {color: [0.8, 0.8, 0.75], ir_reflectance: 0.9}
