# expect: objects[0].shape.mesh.file: mesh path leaves the scenario's directory tree (got '../../../CMakeLists.txt')
name: escaping_path
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: a, class: stationary, shape: {mesh: {file: ../../../CMakeLists.txt}}}
