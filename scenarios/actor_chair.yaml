name: actor_chair
description: Seed 000 Fig. 11 - the chair moved to the left and turned, the lamp, and an actor of cylinders beside the chair swinging an arm.
seed: 41
frames: 45
tasks: [planes, objects, register, dynamic, track, pipeline]
fps: 30
sensors:
  - name: k0
    noise: statistical
    pose: {position: [0, -0.5, 1.0], look_at: [0, 3, 0.8]}
objects:
  - name: floor
    class: background
    shape: {plane: {size: [6, 8]}}
    pose: {position: [0, 1.5, 0]}
    material: {color: [0.55, 0.5, 0.45], ir_reflectance: 0.6}
  - name: back_wall
    class: background
    shape: {box: {size: [5, 0.1, 3]}}
    pose: {position: [0, 3.5, 1.5]}
    material: {color: [0.8, 0.8, 0.75], ir_reflectance: 0.9}
  - name: chair
    class: stationary
    shape: {mesh: {file: meshes/chair.obj}}
    pose: {position: [-0.3, 2.3, 0], rotation: {rpy_deg: [0, 0, 125]}}
    material: {color: [0.45, 0.3, 0.2], ir_reflectance: 0.7}
    template: true
  - name: lamp
    class: stationary
    shape: {mesh: {file: meshes/lamp.obj}}
    pose: {position: [-1.2, 2.9, 0]}
    material: {color: [0.9, 0.85, 0.6], ir_reflectance: 0.8}
    template: true
  - name: actor
    class: human
    shape: {mesh: {file: meshes/actor.obj}}
    material: {color: [0.2, 0.3, 0.7], ir_reflectance: 0.6}
    motion:
      keyframes:
        - {t: 0.0, position: [0.75, 2.5, 0], rotation: {rpy_deg: [0, 0, 10]}}
        - {t: 1.5, position: [0.55, 2.4, 0], rotation: {rpy_deg: [0, 0, 30]}}
  - name: actor_arm
    class: human
    shape: {mesh: {file: meshes/actor_arm.obj}}
    material: {color: [0.85, 0.6, 0.45], ir_reflectance: 0.6}
    motion:
      keyframes:
        - {t: 0.0, position: [0.976, 2.54, 1.42], rotation: {rpy_deg: [0, 0, 10]}}
        - {t: 0.75, position: [0.866, 2.53, 1.42], rotation: {rpy_deg: [-80, 0, 20]}}
        - {t: 1.5, position: [0.75, 2.515, 1.42], rotation: {rpy_deg: [0, 0, 30]}}
lights:
  - {direction: [0.3, 1, -1], intensity: 0.7}
  - {direction: [-0.5, 0.2, -1], intensity: 0.3}
