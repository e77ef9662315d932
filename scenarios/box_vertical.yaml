name: box_vertical
description: Seed 000 Fig. 6 - a box template lying on the floor and the same box standing on end beside it, registered against the lying template.
seed: 31
frames: 1
tasks: [planes, objects, register, pipeline]
random_poses: 50
sensors:
  - name: k0
    noise: statistical
    pose: {position: [0, -0.2, 1.2], look_at: [0, 2.0, 0.3]}
objects:
  - name: floor
    class: background
    shape: {plane: {size: [6, 6]}}
    pose: {position: [0, 1.5, 0]}
    material: {color: [0.55, 0.5, 0.45], ir_reflectance: 0.6}
  - name: back_wall
    class: background
    shape: {box: {size: [5, 0.1, 3]}}
    pose: {position: [0, 3.3, 1.5]}
    material: {color: [0.8, 0.8, 0.75], ir_reflectance: 0.9}
  - name: crate
    class: stationary
    shape: {box: {size: [0.6, 0.35, 0.3]}}
    pose: {position: [-0.45, 1.9, 0.15], rotation: {rpy_deg: [0, 0, 20]}}
    material: {color: [0.7, 0.55, 0.35], ir_reflectance: 0.75}
    template: true
  - name: crate_on_end
    class: stationary
    shape: {box: {size: [0.6, 0.35, 0.3]}}
    pose: {position: [0.5, 2.1, 0.3], rotation: {rpy_deg: [0, 90, 35]}}
    material: {color: [0.7, 0.55, 0.35], ir_reflectance: 0.75}
