name: triangle_planar_calibrated
description: Seed 003's set-up - a green paper triangle on white paper on a table, the Kinect 1.2 m above it looking straight down; the depth bias calibrated first (seed 001, regional quadratic).
depth_calibration: regional_quadratic
seed: 21
random_poses: 200
frames: 1
tasks: [colorseg, pose]
sensors:
  - name: k0
    noise: statistical
    pose: {position: [0, 0, 1.95], rotation: {rpy_deg: [180, 0, 0]}}
objects:
  - name: table
    class: background
    shape: {box: {size: [1.6, 1.2, 0.75]}}
    pose: {position: [0, 0, 0.375]}
    material: {color: [0.55, 0.4, 0.25], ir_reflectance: 0.7}
  - name: paper
    class: background
    shape: {box: {size: [0.6, 0.45, 0.001]}}
    pose: {position: [0.05, 0.0, 0.7505]}
    material: {color: [0.95, 0.95, 0.93], ir_reflectance: 0.9}
  - name: triangle
    class: stationary
    shape: {mesh: {file: meshes/triangle.obj}}
    pose: {position: [0.15, 0.1, 0.751], rotation: {rpy_deg: [0, 0, 30]}}
    material: {color: [0.15, 0.65, 0.2], ir_reflectance: 0.8}
    template: true
