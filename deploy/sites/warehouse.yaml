# A small warehouse: a packing table with an arm, a shelf, a bin, a floor with docking spots.
name: warehouse
workspaces:
  - name: ws_ground
    positions: [position#1, position#2, position#3, position#4]
  - name: ws_table
    furniture: table
    positions: [position#5, position#6, position#7, position#8]
  - name: ws_shelf
    furniture: shelf
    positions: [position#9, position#10, position#11]
  - name: ws_bin
    furniture: bin
    positions: [position#12, position#13]
objects:
  - {name: obj_box, position: position#5, weight: 400}
  - {name: obj_parcel, position: position#6, weight: 900}
  - {name: obj_crate, position: position#9, weight: 6000}
  - {name: obj_label, position: position#10, weight: 20}
  - {name: obj_tape, position: position#2, weight: 150}
users:
  - {name: user#1, position: position#4}
