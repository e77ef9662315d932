name: pose_objects
description: A box and a chair on the floor in front of a wall, for 6-DOF pose estimation from their measured points (seed 003, extended).
seed: 23
random_poses: 200
frames: 1
tasks: [pose]
sensors:
  - name: k0
    noise: statistical
    pose: {position: [0, 0, 1.3], look_at: [0, 2.2, 0.3]}
objects:
  - name: floor
    class: background
    shape: {plane: {size: [6, 6]}}
    pose: {position: [0, 2, 0]}
    material: {color: [0.5, 0.45, 0.4], ir_reflectance: 0.6}
  - name: wall
    class: background
    shape: {box: {size: [6, 0.1, 3]}}
    pose: {position: [0, 3.55, 1.5]}
    material: {color: [0.8, 0.8, 0.75], ir_reflectance: 0.9}
  - name: crate
    class: stationary
    shape: {box: {size: [0.4, 0.3, 0.3]}}
    pose: {position: [-0.45, 1.9, 0.15], rotation: {rpy_deg: [0, 0, 25]}}
    material: {color: [0.7, 0.55, 0.35], ir_reflectance: 0.75}
    template: true
  - name: chair
    class: stationary
    shape: {mesh: {file: meshes/chair.obj}}
    pose: {position: [0.5, 2.1, 0], rotation: {rpy_deg: [0, 0, -35]}}
    material: {color: [0.45, 0.3, 0.2], ir_reflectance: 0.7}
    template: true
