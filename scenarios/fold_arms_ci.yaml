name: fold_arms_ci
description: Seed 001 Fig. 6 (top), short - a person in the open pose folds their arms over 1.4 s, seen by four Kinects of the room at 15 frames/s with statistical noise; the non-rigid tracker's ci scene.
seed: 61
frames: 24
fps: 15
depth_calibration: regional_quadratic
tasks: [nonrigid]
sensors:
  - name: k0
    noise: statistical
    pose: {position: [1.6, -1.6, 2.2], look_at: [0.0, 0.0, 1.0]}
  - name: k1
    noise: statistical
    pose: {position: [-1.6, -1.6, 2.2], look_at: [0.0, 0.0, 1.0]}
  - name: k2
    noise: statistical
    pose: {position: [1.6, 1.6, 1.2], look_at: [0.0, 0.0, 1.0]}
  - name: k3
    noise: statistical
    pose: {position: [-1.6, 1.6, 1.2], look_at: [0.0, 0.0, 1.0]}
objects:
  - {name: floor, class: background, shape: {plane: {size: [4, 4]}}, pose: {position: [0, 0, 0]}, material: {color: [0.5, 0.45, 0.4], ir_reflectance: 0.6}}
  - name: person
    class: human
    shape:
      human:
        clothes: {skin: [0.80, 0.58, 0.46], shirt: [0.20, 0.35, 0.65], trousers: [0.28, 0.28, 0.32], shoes: [0.15, 0.12, 0.10]}
        height: 1.75
        keyframes: [{t: 0, pose: open}, {t: 0.1, pose: open}, {t: 1.5, pose: fold_arms}]
    pose: {position: [0, 0, 0], rotation: {rpy_deg: [0, 0, -90]}}
    material: {color: [0.6, 0.35, 0.3], ir_reflectance: 0.6}
lights:
  - {direction: [0.2, 0.3, -1], intensity: 0.7}
  - {direction: [-0.4, -0.2, -1], intensity: 0.3}
