name: rig_calibrated
description: Three of seed 001's Kinects on the walls of its 4 x 5 x 3 m room, each depth-calibrated on its own wall captures (regional quadratic); the calibration of every device of the rig is scored on walls it never saw.
depth_calibration: regional_quadratic
tasks: [calib]
seed: 12
frames: 1
sensors:
  - name: k0
    noise: statistical
    pose: {position: [-1.85, -2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k5
    noise: statistical
    pose: {position: [0.00, 2.35, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k7
    noise: statistical
    pose: {position: [1.85, 0.00, 1.00], look_at: [0.00, 0.00, 0.9]}
objects:
  - {name: floor, class: background, shape: {plane: {size: [4, 5]}}, pose: {position: [0, 0, 0]}, material: {color: [0.5, 0.45, 0.4], ir_reflectance: 0.6}}
  - {name: wall_north, class: background, shape: {box: {size: [4.2, 0.1, 3]}}, pose: {position: [0, 2.55, 1.5]}, material: {color: [0.8, 0.8, 0.75], ir_reflectance: 0.9}}
  - {name: wall_south, class: background, shape: {box: {size: [4.2, 0.1, 3]}}, pose: {position: [0, -2.55, 1.5]}, material: {color: [0.8, 0.75, 0.75], ir_reflectance: 0.9}}
  - {name: wall_east, class: background, shape: {box: {size: [0.1, 5.2, 3]}}, pose: {position: [2.05, 0, 1.5]}, material: {color: [0.75, 0.8, 0.8], ir_reflectance: 0.9}}
  - {name: wall_west, class: background, shape: {box: {size: [0.1, 5.2, 3]}}, pose: {position: [-2.05, 0, 1.5]}, material: {color: [0.75, 0.75, 0.8], ir_reflectance: 0.9}}
