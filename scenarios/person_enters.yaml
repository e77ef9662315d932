name: person_enters
description: Seed 001's new-object detection - a person folds their arms in the middle of the ten-Kinect room while a second walks in from beyond every Kinect's view at 1.2 m/s and stands beside them for the last 1.2 s; statistical noise with interference, 15 frames/s.
seed: 64
frames: 60
fps: 15
depth_calibration: regional_quadratic
tasks: [capture]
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
  - {name: floor, class: background, shape: {plane: {size: [4, 4]}}, pose: {position: [0, 0, 0]}, material: {color: [0.5, 0.45, 0.4], ir_reflectance: 0.6}}
  - name: person
    class: human
    shape:
      human:
        clothes: {skin: [0.80, 0.58, 0.46], shirt: [0.20, 0.35, 0.65], trousers: [0.28, 0.28, 0.32], shoes: [0.15, 0.12, 0.10]}
        height: 1.75
        keyframes: [{t: 0, pose: open}, {t: 0.1, pose: open}, {t: 2.0, pose: fold_arms}]
    pose: {position: [-0.3, 0.3, 0], rotation: {rpy_deg: [0, 0, -90]}}
    material: {color: [0.6, 0.35, 0.3], ir_reflectance: 0.6}
  - name: visitor
    class: human
    shape:
      human:
        clothes: {skin: [0.62, 0.45, 0.35], shirt: [0.70, 0.22, 0.20], trousers: [0.55, 0.50, 0.38], shoes: [0.20, 0.20, 0.22]}
        height: 1.7
        keyframes: [{t: 0, pose: stand}]
    material: {color: [0.25, 0.35, 0.55], ir_reflectance: 0.6}
    motion:
      keyframes:
        - {t: 0.2, position: [4.2, -0.4, 0], rotation: {rpy_deg: [0, 0, 180]}}
        - {t: 2.8, position: [1.1, -0.4, 0], rotation: {rpy_deg: [0, 0, 180]}}
lights:
  - {direction: [0.2, 0.3, -1], intensity: 0.7}
  - {direction: [-0.4, -0.2, -1], intensity: 0.3}
