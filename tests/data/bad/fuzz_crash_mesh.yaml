# expect: objects[0].shape.mesh.file: cannot read mesh
name: fuzz_crash_mesh
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: a, class: stationary, shape: {mesh: {file: meshes/fuzz_crash.off}}}
