# expect: sensors: a scenario needs at least one sensor
name: no_sensors
sensors: []
