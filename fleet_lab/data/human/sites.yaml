# Sites of the hand-written development set (fleet_lab/data/human). Compact form, expanded by
# fleet_lab/humanset.py: a workspace lists its position numbers (position#k), an object is
# "position grams", a user "position", a robot "position workload skill skill ..." (kind from the
# name, as MultiPlan+ names carry it).
office:
  workspaces: {ws_desk: [1, 2, 3, 4], ws_cupboard: [5, 6], ws_printer: [7, 8], ws_ground: [9, 10, 11, 12]}
  objects: {obj_cup: 1 250, obj_stapler: 5 300, obj_paper_ream: 6 2500, obj_documents: 2 400,
            obj_laptop: 4 1500, obj_coffee_spill: 4 0, obj_toner: 8 900}
  users: {"user#1": 3}
  robots: {ro_arm: 2 3000 pick place wipe, ro_arm2: 5 3000 pick place, ro_arm3: 7 3000 pick place,
           ro_dog: 9 8000 moveto, ro_drone: 10 1000 moveto}
kitchen:
  workspaces: {ws_counter: [1, 2, 3, 4], ws_sink: [5, 6], ws_fridge: [7, 8], ws_dining_table: [9, 10, 11, 12],
               ws_bin: [13], ws_ground: [14, 15, 16]}
  objects: {obj_plate: 1 400, obj_mug: 2 300, obj_empty_jar: 3 200, obj_milk_carton: 7 1100, obj_knife: 4 150,
            obj_plastic_bottle: 10 60, obj_paper_bag: 11 40, obj_juice_spill: 12 0, obj_cutting_board: 5 900}
  users: {"user#1": 9, "user#2": 15}
  robots: {ro_carwitharm: 14 5000 moveto pick place wipe open, ro_arm: 6 2000 pick place polish}
hospital:
  workspaces: {ws_pharmacy: [1, 2, 3], ws_ward: [4, 5, 6, 7], ws_nurse_station: [8, 9], ws_operating_room: [10, 11, 12],
               ws_ground: [13, 14, 15]}
  objects: {obj_medicine_box: 1 300, obj_bandage: 2 50, obj_syringe: 3 20, obj_blood_sample: 8 30,
            obj_thermometer: 9 40, obj_oxygen_tank: 5 14000, obj_scalpel: 10 30}
  users: {"user#1": 11}
  robots: {ro_arm: 2 2000 pick place, ro_arm2: 9 2000 pick place, ro_arm3: 11 2000 pick place unwrap,
           ro_drone: 13 800 moveto, ro_dog: 14 6000 moveto}
lab:
  workspaces: {ws_bench: [1, 2, 3, 4], ws_fume_hood: [5, 6], ws_storage: [7, 8, 9], ws_sink: [10], ws_ground: [11, 12]}
  objects: {obj_beaker_1: 1 200, obj_beaker_2: 2 200, obj_flask: 7 350, obj_pipette: 3 30, obj_microscope: 8 4000,
            obj_sample_tray: 5 600, obj_gloves: 9 80, obj_reagent_bottle: 6 700}
  users: {"user#1": 4}
  robots: {ro_arm: 3 3000 pick place unscrew pour, ro_carwitharm: 11 5000 moveto pick place wipe}
classroom:
  workspaces: {ws_lectern: [1, 2], ws_seat_1: [3], ws_seat_2: [4], ws_seat_3: [5], ws_shelf: [6, 7, 8], ws_ground: [9, 10]}
  objects: {obj_notes_1: 6 100, obj_notes_2: 7 100, obj_notes_3: 8 100, obj_usb_drive: 1 20, obj_remote: 2 90,
            obj_marker: 7 15}
  users: {"user#1": 1, "user#2": 4}
  robots: {ro_human: 9 15000 moveto pick place foldsheet, ro_drone: 10 500 moveto}
hotel:
  workspaces: {ws_bed: [1, 2], ws_wardrobe: [3, 4], ws_bathroom: [5, 6], ws_minibar: [7], ws_ground: [8, 9, 10]}
  objects: {obj_sheet: 1 700, obj_towel: 5 400, obj_pillow: 2 600, obj_suitcase: 3 21000, obj_water_bottle: 7 500,
            obj_key_card: 4 10, obj_bathrobe: 6 1200}
  users: {"user#1": 8}
  robots: {ro_carwitharm: 9 6000 moveto pick place foldsheet wipe}
warehouse:
  workspaces: {ws_loading_dock: [1, 2, 3], ws_rack_a: [4, 5, 6], ws_rack_b: [7, 8, 9], ws_packing_table: [10, 11, 12],
               ws_ground: [13, 14, 15, 16]}
  objects: {obj_pallet: 13 250000, obj_carton_1: 4 3000, obj_carton_2: 5 3500, obj_crate: 11 5000, obj_padlock: 11 200,
            obj_tape_roll: 10 150, obj_scanner: 12 400, obj_parcel: 7 2000}
  users: {"user#1": 14, "user#2": 2}
  robots: {ro_forklift: 15 1000000 moveto, ro_arm: 10 6000 pick place unwrap unlock, ro_arm2: 4 6000 pick place,
           ro_dog: 16 12000 moveto, ro_car: 14 30000 moveto}
greenhouse:
  workspaces: {ws_potting_bench: [1, 2, 3], ws_shed: [4, 5], ws_patio: [6, 7], ws_ground: [8, 9]}
  objects: {obj_watering_can: 4 900, obj_orchid: 1 700, obj_shears: 5 250, obj_seed_bag: 2 500, obj_flower_pot: 3 1200,
            obj_compost_sack: 8 18000}
  users: {"user#1": 6}
  robots: {ro_arm: 2 3000 pick place, ro_arm2: 4 3000 pick place, ro_dog: 9 10000 moveto}
workshop:
  workspaces: {ws_workbench: [1, 2, 3, 4], ws_tool_wall: [5, 6], ws_car_lift: [7, 8], ws_ground: [9, 10, 11]}
  objects: {obj_wrench: 5 500, obj_screwdriver: 6 120, obj_bolt_jar: 1 600, obj_oil_can: 2 1500, obj_tire: 8 11000,
            obj_brake_pad: 3 800, obj_rusty_hinge: 4 200}
  users: {"user#1": 7}
  robots: {ro_arm: 2 4000 pick place unscrew polish, ro_carwitharm: 9 4000 moveto pick place, ro_drone: 10 800 moveto}
restaurant:
  workspaces: {ws_kitchen_pass: [1, 2, 3], ws_table_1: [4, 5], ws_table_2: [6, 7], ws_bar: [8, 9, 10], ws_dish_station: [11, 12]}
  objects: {obj_soup_bowl: 1 700, obj_wine_glass: 8 200, obj_menu: 9 150, obj_bill: 10 10, obj_napkins: 2 100,
            obj_dirty_plates: 5 1600, obj_salt_shaker: 3 120}
  users: {"user#1": 4, "user#2": 6}
  robots: {ro_carwitharm: 11 5000 moveto pick place wipe, ro_arm: 9 2000 pick place polish}
library:
  workspaces: {ws_returns_desk: [1, 2], ws_history_shelf: [3, 4, 5], ws_science_shelf: [6, 7, 8], ws_reading_table: [9, 10, 11],
               ws_ground: [12, 13]}
  objects: {obj_atlas: 1 2200, obj_chemistry_book: 2 900, obj_novel: 9 400, obj_magazine: 10 150, obj_globe: 4 1800,
            obj_reading_lamp: 11 1300}
  users: {"user#1": 9, "user#2": 1}
  robots: {ro_carwitharm: 12 3000 moveto pick place wipe, ro_drone: 13 600 moveto}
studio:
  workspaces: {ws_easel: [1, 2], ws_paint_shelf: [3, 4, 5], ws_sink: [6], ws_ground: [7, 8]}
  objects: {obj_brush: 3 30, obj_palette: 4 300, obj_canvas: 5 900, obj_paint_tube: 3 60, obj_rag: 6 50, obj_paint_drip: 2 0}
  users: {"user#1": 1}
  robots: {ro_arm: 4 2000 pick place, ro_arm2: 2 2000 pick place wipe, ro_dog: 7 8000 moveto}
stage:
  workspaces: {ws_stage: [1, 2, 3], ws_backstage: [4, 5], ws_instrument_room: [6, 7, 8], ws_ground: [9, 10]}
  objects: {obj_violin: 6 500, obj_bow: 7 60, obj_music_stand: 4 2500, obj_sheet_music: 5 80, obj_rosin: 8 20,
            obj_grand_piano: 2 400000}
  users: {"user#1": 1}
  robots: {ro_carwitharm: 9 4000 moveto pick place polish, ro_drone: 10 700 moveto}
firestation:
  workspaces: {ws_engine_bay: [1, 2, 3], ws_gear_room: [4, 5, 6], ws_hall: [7, 8], ws_ground: [9, 10, 11]}
  objects: {obj_fan: 4 6000, obj_helmet: 5 1400, obj_hose: 1 9000, obj_extinguisher: 6 4500, obj_radio: 7 300,
            obj_axe: 2 2500}
  users: {"user#1": 8, "user#2": 3}
  robots: {ro_carwitharm: 9 10000 moveto pick place, ro_dog: 10 12000 moveto, ro_arm: 5 5000 pick place}
