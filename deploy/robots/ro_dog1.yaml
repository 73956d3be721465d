# A quadruped carrier: it moves, carrying what is placed on its back (workload in grams).
name: ro_dog1
kind: dog
workload: 3000
position: position#1
skills: ["moveto(name, position#x)"]
driver: {type: kinematic, default_s: 0.5, durations: {moveto: 1.5}}
namespace: fleet/default
state_period_s: 1.0
stop_grace_s: 2.0
zenoh:
  connect: [tcp/127.0.0.1:7447]   # the router; on another machine: tcp/ROUTER_HOST:7447
