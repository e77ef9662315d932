# Written by scripts/room_scenarios.py.
name: room_10k_empty
description: Seed 001's ten-Kinect rig on its empty 4 x 5 x 3 m room (room_10k without furniture) - what the rig's fusion makes of the room frame alone. Depth calibrated by the regional quadratic.
tasks: [fusion]
seed: 32
frames: 4
depth_calibration: regional_quadratic
sensors:
  - name: k0
    noise: statistical
    pose: {position: [-1.85, -2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k1
    noise: statistical
    pose: {position: [1.85, -2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k2
    noise: statistical
    pose: {position: [1.85, 2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k3
    noise: statistical
    pose: {position: [-1.85, 2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k4
    noise: statistical
    pose: {position: [0.00, -2.35, 2.60], look_at: [0.00, 0.00, 0.9]}
  - name: k5
    noise: statistical
    pose: {position: [0.00, 2.35, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k6
    noise: statistical
    pose: {position: [-1.85, 0.00, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k7
    noise: statistical
    pose: {position: [1.85, 0.00, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k8
    noise: statistical
    pose: {position: [-1.00, -2.35, 1.00], look_at: [0.00, 0.00, 0.9]}
  - name: k9
    noise: statistical
    pose: {position: [1.00, 2.35, 1.00], look_at: [0.00, 0.00, 0.9]}
objects:
  - {name: floor, class: background, shape: {plane: {size: [4, 5]}}, pose: {position: [0, 0, 0]}, material: {color: [0.5, 0.45, 0.4], ir_reflectance: 0.6}}
  - {name: ceiling, class: background, shape: {plane: {size: [4, 5]}}, pose: {position: [0, 0, 3]}, material: {color: [0.9, 0.9, 0.9], ir_reflectance: 0.9}}
  - {name: wall_north, class: background, shape: {box: {size: [4.2, 0.1, 3]}}, pose: {position: [0, 2.55, 1.5]}, material: {color: [0.8, 0.8, 0.75], ir_reflectance: 0.9}}
  - {name: wall_south, class: background, shape: {box: {size: [4.2, 0.1, 3]}}, pose: {position: [0, -2.55, 1.5]}, material: {color: [0.8, 0.75, 0.75], ir_reflectance: 0.9}}
  - {name: wall_east, class: background, shape: {box: {size: [0.1, 5, 3]}}, pose: {position: [2.05, 0, 1.5]}, material: {color: [0.75, 0.8, 0.8], ir_reflectance: 0.9}}
  - {name: wall_west, class: background, shape: {box: {size: [0.1, 5, 3]}}, pose: {position: [-2.05, 0, 1.5]}, material: {color: [0.75, 0.75, 0.8], ir_reflectance: 0.9}}
lights:
  - {direction: [0.2, 0.3, -1], intensity: 0.7}
  - {direction: [-0.4, -0.2, -1], intensity: 0.3}
