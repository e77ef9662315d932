name: move_chair_ci
description: Seed 001 Fig. 9, short - a chair slides 25 cm and turns 30 degrees, a teapot slides along a table and turns 45 degrees, while a person beside them lowers their arms; four Kinects of the room at 15 frames/s with statistical noise. The semi-static models' ci scene.
seed: 71
frames: 16
fps: 15
depth_calibration: regional_quadratic
tasks: [nonrigid, capture]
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
    pose: {position: [0, 0.6, 0], rotation: {rpy_deg: [0, 0, -90]}}
    material: {color: [0.6, 0.35, 0.3], ir_reflectance: 0.6}
  - name: table
    class: stationary
    shape: {mesh: {file: meshes/table.obj}}
    pose: {position: [0.35, -0.45, 0]}
    material: {color: [0.5, 0.35, 0.2], ir_reflectance: 0.7}
  - name: teapot
    class: dynamic
    shape: {mesh: {file: meshes/teapot.obj}}
    material: {color: [0.85, 0.85, 0.8], ir_reflectance: 0.8}
    motion:
      keyframes:
        - {t: 0.0, position: [0.1, -0.45, 0.76]}
        - {t: 0.1, position: [0.1, -0.45, 0.76]}
        - {t: 1.0, position: [0.35, -0.35, 0.76], rotation: {rpy_deg: [0, 0, 45]}}
  - name: chair
    class: dynamic
    shape: {mesh: {file: meshes/chair.obj}}
    material: {color: [0.45, 0.3, 0.2], ir_reflectance: 0.7}
    motion:
      keyframes:
        - {t: 0.0, position: [-0.8, 0.05, 0]}
        - {t: 0.1, position: [-0.8, 0.05, 0]}
        - {t: 1.0, position: [-0.55, -0.05, 0], rotation: {rpy_deg: [0, 0, 30]}}
lights:
  - {direction: [0.2, 0.3, -1], intensity: 0.7}
  - {direction: [-0.4, -0.2, -1], intensity: 0.3}
