# expect: YAML syntax error at line
name: yaml_syntax
sensors:
  - {name: k0, noise: ideal, pose: {position: [0, 0, 1], look_at: [0, 3, 1]}}
objects: [ {name: a
