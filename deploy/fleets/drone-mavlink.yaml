# The office with a drone flown through MAVLink: its agent runs the `mavlink` driver against a
# vehicle that speaks MAVLink. Here that vehicle is the simulated ArduCopter-like quadrotor of
# `fleet sim`; the same agent flies ArduPilot/PX4 SITL or a real copter with another
# `connection` (deploy/README.md, "MAVLink drones").
#
#   fleet up deploy/fleets/drone-mavlink.yaml          # router first, then the rest
#   fleet sim --site office --mavlink ro_drone1=tcp:127.0.0.1:5760,udpout:127.0.0.1:14550,at=position#2
#   mavproxy.py --master=udpin:127.0.0.1:14550          # optional: watch it from a ground station
#   fleet mission --goal obj_cup@position#1 --wait      # the arm hands the cup to the drone
#
# The agent waits up to connect_timeout_s for the vehicle's heartbeat, so `fleet sim` may start
# after `fleet up`. The arm here is kinematic (no physics): in the world only the drone moves.
namespace: fleet/default
router: {listen: [tcp/127.0.0.1:7447]}
observer: {db: ../../runs/fleet-drone.db}
planner: {site: office, backend: symbolic, max_missions: 4, call_timeout_s: 180}
ready_timeout_s: 120
agents:
  - ../robots/ro_arm1.yaml
  - name: ro_drone1
    kind: drone
    workload: 500
    position: position#2
    skills: ["moveto(name, position#x)"]
    state_period_s: 0.5
    driver:
      type: mavlink
      connection: tcp:127.0.0.1:5760        # SITL's serial0 is tcp:5760 too
      autopilot: ardupilot
      altitude_m: 1.5                      # cruise height above the local origin (the floor)
      connect_timeout_s: 300
      # object weights (grams; or `site: PATH` to a site file, relative to the agent's working
      # directory): a load heavier than the workload never takes off
      payloads: {obj_cup: 250, obj_coffee: 80, obj_tissue: 60, obj_stapler: 300}
      # local NED [north, east, down] in metres of the office site's positions, as the
      # simulated vehicle's EKF origin (the world's origin) sees them:
      # sim_world.mavlink_vehicle.ned_positions(layout) prints them (see deploy/README.md)
      positions:
        position#1: [-1.75, -0.5, 0.0]
        position#2: [-1.75, 0.5, 0.0]
        position#3: [0.25, -0.573, -0.74]
        position#4: [0.469, -0.779, -0.74]
        position#5: [0.469, -1.081, -0.74]
        position#6: [0.25, -1.287, -0.74]
        position#7: [0.25, 1.287, -0.8]
        position#8: [0.25, 0.573, -0.8]
