# `fleet up deploy/fleets/office.yaml`: a whole fleet on this machine, kinematic robots.
# Then: fleet robots; fleet mission "wipe the coffee on the desk" --wait; fleet missions.
namespace: fleet/default
router: {listen: [tcp/127.0.0.1:7447]}
observer: {db: ../../runs/fleet.db}
planner: {site: office, backend: symbolic, max_missions: 4}
agents:
  - ../robots/ro_dog1.yaml
  - ../robots/ro_arm1.yaml
  - name: ro_drone1
    kind: drone
    workload: 500
    position: position#2
    skills: ["moveto(name, position#x)"]
    driver: {type: kinematic, default_s: 0.5}
