# The office service scenario (the paper's demo): coffee was spilled on the desk. A quadruped
# fetches the tissues from the cabinet (its arm loads them onto the dog's back) and brings them to
# the desk; the desk arm lifts the cup to hand it to the user, then wipes the coffee with a tissue.
name: office
workspaces:
  - name: ws_ground
    positions: [position#1, position#2]
  - name: ws_desk
    furniture: desk
    positions: [position#3, position#4, position#5, position#6]
  - name: ws_cabinet
    furniture: cabinet
    positions: [position#7, position#8]
objects:
  - {name: obj_cup, position: position#3, weight: 250}
  - {name: obj_coffee, position: position#4, weight: 80}
  - {name: obj_tissue, position: position#8, weight: 60}
  - {name: obj_stapler, position: position#7, weight: 300}
users:
  - {name: user#1, position: position#5}
