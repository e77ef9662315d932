name: walls_calibrated
description: The walls of seed 000's Fig. 9 seen by a device whose depth bias was calibrated first (seed 001's regional quadratic on 20 x 15 blocks, fitted on its own captures of a flat wall at 0.8-4.0 m).
depth_calibration: regional_quadratic
seed: 11
frames: 6
sensors:
  - name: k0
    noise: statistical
    pose: {position: [0, 0, 1.0], look_at: [0, 3, 0.7]}
objects:
  - name: wall_left
    class: background
    shape: {box: {size: [3.2, 0.1, 2.5]}}
    pose: {position: [-1.13, 2.27, 1.25], rotation: {rpy_deg: [0, 0, 45]}}
    material: {color: [0.8, 0.8, 0.75], ir_reflectance: 0.9}
  - name: wall_right
    class: background
    shape: {box: {size: [3.2, 0.1, 2.5]}}
    pose: {position: [1.13, 2.27, 1.25], rotation: {rpy_deg: [0, 0, -45]}}
    material: {color: [0.75, 0.8, 0.8], ir_reflectance: 0.9}
  - name: floor
    class: background
    shape: {plane: {size: [6, 6]}}
    pose: {position: [0, 2, 0]}
    material: {color: [0.5, 0.45, 0.4], ir_reflectance: 0.6}
