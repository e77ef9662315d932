name: sit_chair
description: Seed 001 Fig. 6 (bottom) - a person in the open pose lowers their arms, steps back onto a chair and sits down over 1.9 s in the ten-Kinect room, each Kinect depth-calibrated (regional quadratic), statistical noise with interference, 30 frames/s; the chair is a semi-static model the person must not sink into.
seed: 73
frames: 60
fps: 30
depth_calibration: regional_quadratic
tasks: [nonrigid, capture]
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
  - name: chair
    class: stationary
    shape: {mesh: {file: meshes/chair.obj}}
    pose: {position: [0, 0.2, 0]}
    material: {color: [0.45, 0.3, 0.2], ir_reflectance: 0.7}
  - name: person
    class: human
    shape:
      human:
        clothes: {skin: [0.80, 0.58, 0.46], shirt: [0.20, 0.35, 0.65], trousers: [0.28, 0.28, 0.32], shoes: [0.15, 0.12, 0.10]}
        height: 1.66
        girth: 1.1
        seat: 0.47
        keyframes: [{t: 0, pose: open}, {t: 0.1, pose: open}, {t: 0.6, pose: stand}, {t: 1.9, pose: sit}]
    pose: {position: [0, -0.2, 0], rotation: {rpy_deg: [0, 0, -90]}}
    material: {color: [0.6, 0.35, 0.3], ir_reflectance: 0.6}
    motion: {keyframes: [{t: 0.6, position: [0, -0.2, 0], rotation: {rpy_deg: [0, 0, -90]}}, {t: 1.9, position: [0, 0.28, 0], rotation: {rpy_deg: [0, 0, -90]}}]}
lights:
  - {direction: [0.2, 0.3, -1], intensity: 0.7}
  - {direction: [-0.4, -0.2, -1], intensity: 0.3}
