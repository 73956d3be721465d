# The office fleet in the secure mode: mutual TLS, each node with its own certificate, and an
# ACL generated from this file (deploy/README.md, "Security").
#   fleet certs runs/tls --fleet deploy/fleets/office-secure.yaml   (once; keys stay in runs/tls)
#   fleet up deploy/fleets/office-secure.yaml --logs runs/office
#   fleet mission "wipe the coffee on the desk" --wait --zenoh-config runs/office/zenoh/operator.json5
#   fleet join deploy/robots/ro_car1.yaml --run runs/office      (hot-add a robot)
namespace: fleet/default
security: {certs: ../../runs/tls}   # relative to this file
router: {listen: [tls/127.0.0.1:7447]}   # another machine: tls/0.0.0.0:7447 and --router-san
observer: {db: ../../runs/fleet.db}
planner: {site: office, backend: symbolic, max_missions: 4}
agents:   # one entry per robot: each has its own certificate
  - ../robots/ro_dog1.yaml
  - ../robots/ro_arm1.yaml
