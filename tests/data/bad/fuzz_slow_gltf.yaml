# expect: objects[0].shape.mesh.file: malformed glTF
name: fuzz_slow_gltf
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: a, class: stationary, shape: {mesh: {file: meshes/fuzz_slow.gltf}}}
