# expect: sensors[0].pose.position: the sensor is inside objects[0] ('cube')
name: sensor_inside_mesh
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: cube, class: stationary, shape: {mesh: {file: meshes/cube.off, scale: 20}}, pose: {position: [0, 0, 1]}}
