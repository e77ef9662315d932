name: shadow
description: A box 1.5 m in front of a wall at 2.5 m; the projector shadow falls to its left.
seed: 2
frames: 3
sensors:
  - name: k0
    noise: ideal
    pose: {position: [0, 0, 1.0], look_at: [0, 3, 1.0]}
objects:
  - name: wall
    class: background
    shape: {box: {size: [8, 0.1, 6]}}
    pose: {position: [0, 2.55, 1.0]}      # front face at 2.5 m
    material: {color: [0.8, 0.8, 0.75], ir_reflectance: 0.9}
  - name: box
    class: stationary
    shape: {box: {size: [0.3, 0.3, 0.3]}}
    pose: {position: [0, 1.65, 1.0]}      # front face at 1.5 m
    material: {color: [0.7, 0.3, 0.2], ir_reflectance: 0.8}
