# expect: sensors[0].pose.position: the sensor is inside objects[0] ('crate')
name: sensor_inside_box
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects:
  - {name: crate, class: background, shape: {box: {size: [1, 1, 3]}}, pose: {position: [0, 0, 1]}}
