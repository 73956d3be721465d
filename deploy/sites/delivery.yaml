# Parcel delivery by air: a drone hops between a loading bench, a shelf and the floor.
name: delivery
workspaces:
  - name: ws_ground
    positions: [position#1, position#2, position#3]
  - name: ws_bench
    furniture: bench
    positions: [position#4, position#5]
  - name: ws_shelf
    furniture: shelf
    positions: [position#6, position#7]
objects:
  - {name: obj_letter, position: position#1, weight: 50}
  - {name: obj_package, position: position#4, weight: 300}
  - {name: obj_brick, position: position#5, weight: 3000}
users:
  - {name: user#1, position: position#3}
