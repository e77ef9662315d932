# expect: tasks[1]: task listed twice
name: tasks_twice
tasks: [planes, planes]
sensors:
  - {name: k0, pose: {position: [0, 0, 1]}}
