# A wheeled carrier, e.g. to hot-add to a running fleet: fleet join deploy/robots/ro_car1.yaml --run LOGS
name: ro_car1
kind: car
workload: 5000
position: position#2
skills: ["moveto(name, position#x)"]
driver: {type: kinematic, default_s: 0.5, durations: {moveto: 1.5}}
namespace: fleet/default
state_period_s: 1.0
stop_grace_s: 2.0
zenoh:
  connect: [tcp/127.0.0.1:7447]   # plain mode; a --zenoh-config file (secure mode) brings its own
