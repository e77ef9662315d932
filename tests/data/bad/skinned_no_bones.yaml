# expect: objects[0].shape.skinned.file: the file has no bones (use shape: mesh for a rigid mesh)
name: skinned_no_bones
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: p, class: human, shape: {skinned: {file: meshes/cube.off}}, pose: {position: [0, 3, 0]}}
