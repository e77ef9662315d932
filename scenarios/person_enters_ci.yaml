name: person_enters_ci
description: Seed 001's new-object detection, short - a person lowers their arms in the room while a second walks in briskly from beyond every Kinect's view (2.1 m/s), four Kinects at 15 frames/s with statistical noise. The capture system's ci scene.
seed: 73
frames: 20
fps: 15
depth_calibration: regional_quadratic
tasks: [capture]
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
        keyframes: [{t: 0, pose: open}, {t: 0.1, pose: open}, {t: 1.0, pose: stand}]
    pose: {position: [-0.3, 0.4, 0], rotation: {rpy_deg: [0, 0, -90]}}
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
        - {t: 0.0, position: [4.0, -0.4, 0], rotation: {rpy_deg: [0, 0, 180]}}
        - {t: 1.33, position: [1.2, -0.4, 0], rotation: {rpy_deg: [0, 0, 180]}}
lights:
  - {direction: [0.2, 0.3, -1], intensity: 0.7}
  - {direction: [-0.4, -0.2, -1], intensity: 0.3}
