# A stationary arm on the desk: it reaches every position of its workspace.
name: ro_arm1
kind: arm
workload: 1000
position: position#3
skills: ["pick(name)", "place(position#x)", "wipe(name)"]
driver: {type: kinematic, default_s: 0.5, durations: {wipe: 1.0}}
namespace: fleet/default
zenoh:
  connect: [tcp/127.0.0.1:7447]
