name: capture_tune
description: Tuning only (never reported) - seed 001's capture system on the ten-Kinect room, statistical noise with interference - a person turned 15 degrees from fold_arms' folds their arms over 1.2 s, 15 frames/s.
seed: 63
frames: 20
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
        keyframes: [{t: 0, pose: open}, {t: 0.1, pose: open}, {t: 1.3, pose: fold_arms}]
    pose: {position: [0, 0, 0], rotation: {rpy_deg: [0, 0, -75]}}
    material: {color: [0.6, 0.35, 0.3], ir_reflectance: 0.6}
lights:
  - {direction: [0.2, 0.3, -1], intensity: 0.7}
  - {direction: [-0.4, -0.2, -1], intensity: 0.3}
