# A home kitchen: a counter with an arm, a dining table, the floor. Object skills live here:
# wipe the juice, unscrew the jar, polish the glass, press the kettle's switch.
name: kitchen
workspaces:
  - name: ws_ground
    positions: [position#1, position#2]
  - name: ws_kitchen
    furniture: counter
    positions: [position#3, position#4, position#5, position#6, position#7]
  - name: ws_table
    furniture: table
    positions: [position#8, position#9]
objects:
  - {name: obj_jar, position: position#3, weight: 350}
  - {name: obj_juice, position: position#4, weight: 100}
  - {name: obj_glass, position: position#5, weight: 200}
  - {name: obj_kettle, position: position#6, weight: 900}
  - {name: obj_apple, position: position#8, weight: 180}
  - {name: obj_plate, position: position#9, weight: 400}
users:
  - {name: user#1, position: position#9}
