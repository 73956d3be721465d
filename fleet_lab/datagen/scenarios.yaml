# Scenario types for `fleet data generate`. Each: a family, the places (each becomes a workspace
# ws_<place>), movable objects with their weight in grams, object skills with their target (an
# object listed above, or a fixed thing such as a stain or a lock, added when a task needs it),
# and heavy things used for the lack-of-load (LoL) subset.
# family: office
- {name: open-plan office, family: office, places: [desk, bookshelf, printer_table, meeting_table, filing_cabinet],
   objects: {stapler: 180, folder: 300, laptop: 1400, coffee_mug: 350, keyboard: 900, notebook: 250},
   skills: {wipe: coffee_stain, unlock: drawer_lock, press: printer_button}, heavy: {photocopier: 60000}}
- {name: reception desk, family: office, places: [front_desk, waiting_table, mail_shelf, cabinet],
   objects: {visitor_badge: 20, parcel: 1200, pen_holder: 150, clipboard: 200, flower_vase: 900},
   skills: {unwrap: parcel, wipe: counter_spill, unlock: key_box}, heavy: {water_dispenser: 35000}}
- {name: meeting room, family: office, places: [conference_table, side_table, projector_stand, whiteboard_shelf],
   objects: {projector_remote: 120, marker_box: 200, water_jug: 1500, laptop: 1500, conference_phone: 800},
   skills: {wipe: whiteboard, press: projector_button, polish: water_jug}, heavy: {conference_table_top: 70000}}
- {name: copy room, family: office, places: [copier_table, paper_shelf, sorting_table, bin],
   objects: {paper_ream: 2300, toner_cartridge: 900, stack_of_copies: 600, envelope_box: 700},
   skills: {open: toner_cartridge, press: copier_button, unwrap: paper_ream}, heavy: {copier: 90000}}
- {name: executive suite, family: office, places: [executive_desk, credenza, coffee_table, bookcase],
   objects: {award_trophy: 1100, fountain_pen: 40, contract_folder: 350, whisky_glass: 300, desk_lamp: 1300},
   skills: {polish: award_trophy, unlock: safe_lock, wipe: desk_surface}, heavy: {safe: 120000}}
- {name: server room, family: office, places: [rack_shelf, work_bench, spare_parts_shelf, cable_cabinet],
   objects: {hard_drive: 650, network_switch: 2400, cable_bundle: 800, usb_stick: 15, label_printer: 1200},
   skills: {unscrew: rack_panel, unlock: cable_cabinet_lock, press: reset_button}, heavy: {ups_battery: 45000}}
- {name: co-working space, family: office, places: [hot_desk, locker_wall, kitchenette_counter, lounge_table],
   objects: {headphones: 300, tablet: 500, thermos: 700, charger: 200, sketchbook: 450},
   skills: {unlock: locker_lock, wipe: table_crumbs, polish: thermos}, heavy: {arcade_cabinet: 80000}}
- {name: mail room, family: office, places: [sorting_bench, pigeonholes, outgoing_tray, scale_table],
   objects: {letter_bundle: 400, small_parcel: 1500, padded_envelope: 250, stamp_roll: 60, tape_dispenser: 500},
   skills: {unwrap: small_parcel, press: franking_button, unlock: postbox_lock}, heavy: {mail_cart: 40000}}
# family: domestic
- {name: kitchen, family: domestic, places: [counter, fridge_shelf, stove, dining_table, cupboard],
   objects: {apple: 180, milk_bottle: 1100, cutting_board: 900, frying_pan: 1600, salt_shaker: 120, bread_loaf: 500},
   skills: {wipe: counter_spill, unscrew: jam_jar, open: cereal_box}, heavy: {refrigerator: 85000}}
- {name: living room, family: domestic, places: [sofa, coffee_table, tv_stand, bookshelf, side_table],
   objects: {remote_control: 150, magazine: 250, cushion: 600, teacup: 250, photo_frame: 700, board_game: 900},
   skills: {wipe: coffee_table_stain, polish: photo_frame, press: lamp_switch}, heavy: {piano: 250000}}
- {name: bedroom, family: domestic, places: [bed, nightstand, wardrobe, dresser, window_sill],
   objects: {bedsheet: 900, alarm_clock: 350, pillow: 700, book: 450, slippers: 400},
   skills: {foldsheet: bedsheet, unlock: jewellery_box, press: lamp_button}, heavy: {wardrobe_frame: 95000}}
- {name: bathroom, family: domestic, places: [sink, bathtub_edge, towel_rack, cabinet],
   objects: {towel: 500, shampoo_bottle: 450, toothbrush_cup: 200, soap_bar: 120, hair_dryer: 800},
   skills: {foldsheet: towel, wipe: mirror, unscrew: shampoo_bottle}, heavy: {washing_machine: 70000}}
- {name: home garage, family: domestic, places: [workbench, tool_wall, storage_rack, car_hood],
   objects: {hammer: 700, screwdriver_set: 900, paint_can: 2500, bicycle_helmet: 400, extension_cord: 1300},
   skills: {unscrew: paint_can, wipe: oil_stain, unlock: tool_chest_lock}, heavy: {car_engine: 180000}}
- {name: laundry room, family: domestic, places: [washer_top, folding_table, drying_rack, shelf],
   objects: {laundry_basket: 1800, detergent_bottle: 2200, clean_shirt: 300, sock_pair: 80, bedsheet: 950},
   skills: {foldsheet: bedsheet, unscrew: detergent_bottle, press: dryer_button}, heavy: {tumble_dryer: 60000}}
- {name: nursery, family: domestic, places: [crib, changing_table, toy_shelf, rocking_chair],
   objects: {teddy_bear: 300, baby_bottle: 250, blanket: 600, rattle: 90, diaper_pack: 1500},
   skills: {foldsheet: blanket, unscrew: baby_bottle, wipe: changing_mat}, heavy: {crib_frame: 40000}}
- {name: dining room, family: domestic, places: [dining_table, sideboard, serving_cart, china_cabinet],
   objects: {wine_glass: 200, serving_bowl: 1100, candle_holder: 600, napkin_stack: 150, salad_plate: 500},
   skills: {polish: candle_holder, wipe: wine_spill, unlock: china_cabinet_lock}, heavy: {sideboard_unit: 90000}}
- {name: home office, family: domestic, places: [desk, printer_stand, bookshelf, filing_drawer],
   objects: {document: 60, laptop: 1300, coffee_cup: 300, webcam: 150, desk_organizer: 700},
   skills: {unlock: drawer_lock, wipe: desk_spill, press: printer_button}, heavy: {filing_cabinet: 55000}}
- {name: attic, family: domestic, places: [storage_shelf, old_trunk, window_ledge, rafters_platform],
   objects: {photo_album: 1200, christmas_lights: 900, old_lamp: 1700, toy_box: 2500, hat_box: 600},
   skills: {unlock: trunk_lock, wipe: dusty_window, unwrap: hat_box}, heavy: {antique_dresser: 110000}}
- {name: balcony, family: domestic, places: [railing_shelf, planter_bench, bistro_table, storage_box],
   objects: {watering_can: 1500, flower_pot: 2000, garden_gloves: 150, bird_feeder: 800, seed_packet: 40},
   skills: {wipe: bistro_table_top, open: storage_box_lid, polish: watering_can}, heavy: {barbecue_grill: 45000}}
- {name: TV room, family: domestic, places: [couch, media_console, armchair, snack_table],
   objects: {remote_control: 50, popcorn_bowl: 400, game_controller: 250, soda_can: 350, throw_blanket: 900},
   skills: {foldsheet: throw_blanket, wipe: soda_spill, press: console_button}, heavy: {television: 30000}}
- {name: pantry, family: domestic, places: [top_shelf, middle_shelf, floor_bin, spice_rack],
   objects: {rice_bag: 2000, pasta_box: 500, olive_oil: 1000, honey_jar: 450, tea_tin: 200},
   skills: {unscrew: honey_jar, open: pasta_box, wipe: flour_spill}, heavy: {flour_sack: 25000}}
- {name: study, family: domestic, places: [writing_desk, globe_stand, reading_chair, bookcase],
   objects: {encyclopedia: 2200, magnifying_glass: 250, letter_opener: 90, ink_bottle: 150, chess_set: 1400},
   skills: {polish: magnifying_glass, unscrew: ink_bottle, unlock: desk_drawer_lock}, heavy: {grandfather_clock: 80000}}
# family: street
- {name: sidewalk, family: street, places: [bench, bus_shelter, trash_bin, lamp_post_base],
   objects: {lost_wallet: 200, umbrella: 600, soda_bottle: 500, newspaper: 300, shopping_bag: 1500},
   skills: {press: crossing_button, wipe: graffiti, unlock: bike_lock}, heavy: {street_planter: 200000}}
- {name: city park, family: street, places: [picnic_table, fountain_edge, playground_deck, recycling_bin],
   objects: {frisbee: 180, picnic_basket: 2500, water_bottle: 600, kite: 400, dog_leash: 200},
   skills: {wipe: picnic_table_mess, press: fountain_button, unwrap: picnic_basket}, heavy: {park_bench: 90000}}
- {name: beach, family: street, places: [lifeguard_tower, beach_bar, sunbed, bin],
   objects: {glass_bottle: 100, beach_ball: 300, sunscreen: 250, towel: 600, cooler_box: 4500},
   skills: {foldsheet: towel, unscrew: sunscreen, open: cooler_box}, heavy: {jet_ski: 300000}}
- {name: bus stop, family: street, places: [shelter_bench, ticket_machine, timetable_board, litter_bin],
   objects: {ticket: 5, backpack: 2000, coffee_cup: 300, phone: 200, glove: 80},
   skills: {press: ticket_button, wipe: bench_stain, polish: timetable_board_glass}, heavy: {shelter_panel: 60000}}
- {name: market street, family: street, places: [fruit_stall, fish_counter, flower_stand, cash_desk],
   objects: {orange_crate: 3500, fish_box: 4000, bouquet: 600, cash_box: 2500, price_board: 900},
   skills: {unlock: cash_box, wipe: counter_scales, unwrap: bouquet}, heavy: {market_cart: 150000}}
- {name: parking lot, family: street, places: [pay_station, kerb, car_roof, barrier_booth],
   objects: {parking_ticket: 5, car_keys: 100, traffic_cone: 2500, fuel_can: 4000, ice_scraper: 250},
   skills: {press: barrier_button, unscrew: fuel_can, wipe: windscreen}, heavy: {parked_car: 1200000}}
- {name: town square, family: street, places: [fountain_rim, statue_plinth, cafe_table, notice_board],
   objects: {pigeon_feed: 400, flyer_stack: 500, espresso_cup: 150, lost_hat: 200, tourist_map: 60},
   skills: {polish: statue_plaque, wipe: cafe_table_top, unwrap: flyer_stack}, heavy: {statue: 900000}}
- {name: bicycle lane, family: street, places: [repair_stand, bike_rack, rest_bench, signal_box],
   objects: {bike_pump: 600, spare_tube: 200, helmet: 400, water_flask: 700, lights_set: 250},
   skills: {unlock: rack_lock, unscrew: valve_cap, press: signal_button}, heavy: {cargo_bike: 45000}}
# family: exploration
- {name: cave survey, family: exploration, places: [ledge, rock_shelf, camp_table, crevice],
   objects: {rock_sample: 900, headlamp: 300, rope_coil: 2500, survey_marker: 150, gas_sensor: 700},
   skills: {unscrew: sample_canister, press: beacon_button, wipe: lens_cover}, heavy: {boulder: 500000}}
- {name: planetary base, family: exploration, places: [airlock_shelf, lab_bench, rover_bay, storage_locker],
   objects: {soil_sample: 400, oxygen_canister: 3500, spare_battery: 2800, sensor_probe: 1200, ration_pack: 500},
   skills: {unscrew: sample_vial, unlock: storage_locker_lock, press: airlock_button}, heavy: {habitat_module: 2000000}}
- {name: disaster site, family: exploration, places: [rubble_pile, triage_table, supply_crate, collapsed_wall],
   objects: {first_aid_kit: 2000, radio: 900, water_jerrycan: 5000, thermal_blanket: 300, flashlight: 400},
   skills: {unwrap: thermal_blanket, press: radio_button, open: supply_crate_lid}, heavy: {concrete_slab: 800000}}
- {name: forest trail, family: exploration, places: [trail_marker, fallen_log, ranger_hut_shelf, stream_bank],
   objects: {water_sample: 500, trail_camera: 700, binoculars: 800, seed_pouch: 100, compass: 120},
   skills: {unscrew: sample_bottle, wipe: camera_lens, press: camera_button}, heavy: {tree_trunk: 700000}}
- {name: mine shaft, family: exploration, places: [ore_cart, tool_shelf, ventilation_panel, shaft_ledge],
   objects: {ore_sample: 1800, gas_detector: 600, pickaxe: 2600, helmet_lamp: 350, core_drill_bit: 1500},
   skills: {unscrew: vent_cover, press: alarm_button, wipe: detector_screen}, heavy: {mine_cart: 400000}}
- {name: arctic station, family: exploration, places: [ice_core_rack, instrument_mast, hut_table, sledge],
   objects: {ice_core: 3000, weather_sensor: 900, thermos: 700, snow_goggles: 150, data_logger: 500},
   skills: {unscrew: sensor_housing, wipe: instrument_window, unlock: hut_box_lock}, heavy: {snowmobile: 250000}}
- {name: desert outpost, family: exploration, places: [solar_panel_frame, tent_table, water_tank_stand, supply_shelf],
   objects: {sand_sample: 700, water_bottle: 1500, solar_charger: 900, map_case: 400, sun_hat: 150},
   skills: {wipe: solar_panel, unscrew: water_tank_cap, open: map_case}, heavy: {generator: 120000}}
- {name: deep-sea lab, family: exploration, places: [sample_tank, dive_locker, control_desk, pressure_hatch],
   objects: {coral_sample: 600, dive_mask: 500, underwater_camera: 1500, depth_gauge: 300, specimen_jar: 900},
   skills: {unscrew: specimen_jar, press: hatch_button, wipe: porthole}, heavy: {submersible: 3000000}}
# family: warehouse
- {name: distribution centre, family: warehouse, places: [rack, packing_station, loading_dock, conveyor],
   objects: {carton: 4000, pallet_label: 10, shrink_wrap_roll: 3000, scanner: 500, small_box: 1200, tote: 1500},
   skills: {unwrap: pallet_bundle, press: conveyor_button, open: carton}, heavy: {loaded_pallet: 600000}}
- {name: cold storage, family: warehouse, places: [freezer_rack, chiller_shelf, sorting_table, dispatch_bay],
   objects: {ice_cream_box: 2500, vaccine_cooler: 3000, frozen_fish: 4000, temperature_logger: 200, meat_crate: 5000},
   skills: {unlock: freezer_door_lock, press: alarm_reset, wipe: frosted_window}, heavy: {ice_block: 200000}}
- {name: parcel hub, family: warehouse, places: [intake_belt, sorting_bin, outbound_cage, scale_station],
   objects: {parcel: 2200, letter_tray: 900, returns_bag: 1500, courier_box: 3500, label_roll: 300},
   skills: {unwrap: parcel, press: belt_button, unlock: cage_lock}, heavy: {roll_cage: 90000}}
- {name: spare parts store, family: warehouse, places: [bin_shelf, counter, high_rack, inspection_table],
   objects: {bearing: 700, gasket_set: 300, bolt_box: 2000, filter_cartridge: 900, drive_belt: 600},
   skills: {unscrew: bolt_box, open: filter_cartridge, wipe: counter_oil}, heavy: {gearbox: 180000}}
- {name: e-commerce fulfilment, family: warehouse, places: [pick_shelf, pack_table, returns_rack, shipping_lane],
   objects: {shoe_box: 1200, phone_case: 80, book_pack: 1800, toy_robot: 900, gift_bag: 400},
   skills: {unwrap: gift_bag, open: shoe_box, press: printer_button}, heavy: {shelving_unit: 150000}}
- {name: furniture warehouse, family: warehouse, places: [showroom_platform, flatpack_rack, assembly_table, dock],
   objects: {chair_cushion: 800, lamp_shade: 600, screw_pack: 400, table_leg: 2500, drawer_knob: 50},
   skills: {unwrap: lamp_shade, unscrew: table_leg, polish: drawer_knob}, heavy: {wardrobe_box: 120000}}
- {name: pharmacy warehouse, family: warehouse, places: [medicine_rack, cold_cabinet, picking_table, courier_hatch],
   objects: {pill_box: 300, insulin_pack: 400, bandage_carton: 1500, syrup_bottle: 700, thermometer: 100},
   skills: {unlock: cold_cabinet_lock, unscrew: syrup_bottle, unwrap: bandage_carton}, heavy: {medicine_pallet: 400000}}
- {name: textile depot, family: warehouse, places: [fabric_rack, cutting_table, folding_station, dispatch_shelf],
   objects: {fabric_roll: 4500, thread_box: 600, tablecloth: 900, sample_swatch: 50, button_jar: 400},
   skills: {foldsheet: tablecloth, unscrew: button_jar, unwrap: fabric_roll}, heavy: {loom: 350000}}
# family: lab
- {name: chemistry lab, family: lab, places: [fume_hood, lab_bench, reagent_shelf, sink_counter, balance_table],
   objects: {beaker: 300, reagent_bottle: 900, test_tube_rack: 600, pipette: 40, flask: 450},
   skills: {unscrew: reagent_bottle, wipe: bench_spill, press: hood_button}, heavy: {gas_cylinder: 65000}}
- {name: biology lab, family: lab, places: [microscope_bench, incubator_shelf, culture_hood, sample_fridge],
   objects: {petri_dish: 50, sample_vial: 30, microscope_slide: 10, culture_flask: 400, glove_box: 300},
   skills: {unscrew: culture_flask, unlock: sample_fridge_lock, wipe: hood_surface}, heavy: {centrifuge: 80000}}
- {name: clean room, family: lab, places: [wafer_station, inspection_unit, analysis_unit, gowning_bench],
   objects: {sample: 50, wafer_carrier: 800, mask_reticle: 300, tweezers: 30, wafer_box: 1200},
   skills: {press: interlock_button, wipe: inspection_window, open: wafer_box}, heavy: {lithography_part: 500000}}
- {name: physics lab, family: lab, places: [optics_table, laser_bench, equipment_rack, desk],
   objects: {lens: 200, mirror_mount: 500, power_meter: 900, oscilloscope_probe: 100, calibration_block: 1500},
   skills: {wipe: lens, press: laser_interlock, unscrew: mirror_mount}, heavy: {vacuum_chamber: 300000}}
- {name: pharmacy lab, family: lab, places: [compounding_bench, dispensary_shelf, sterile_hood, label_desk],
   objects: {mortar: 900, capsule_tray: 400, ointment_jar: 300, measuring_cylinder: 250, prescription_bag: 150},
   skills: {unscrew: ointment_jar, unwrap: prescription_bag, wipe: hood_glass}, heavy: {pill_press: 200000}}
- {name: robotics lab, family: lab, places: [test_bench, parts_shelf, charging_dock, soldering_station],
   objects: {servo_motor: 300, battery_pack: 1500, camera_module: 120, gripper: 900, circuit_board: 200},
   skills: {unscrew: gripper, press: emergency_stop, wipe: camera_module}, heavy: {industrial_robot: 900000}}
- {name: electronics workshop, family: lab, places: [workbench, component_drawers, testing_rig, repair_shelf],
   objects: {multimeter: 400, soldering_iron: 300, resistor_box: 200, phone_to_repair: 180, cable_reel: 1500},
   skills: {unscrew: phone_to_repair, press: power_button, unlock: component_cabinet_lock}, heavy: {reflow_oven: 90000}}
- {name: materials lab, family: lab, places: [tensile_tester, sample_shelf, furnace_table, polishing_station],
   objects: {metal_specimen: 800, ceramic_tile: 600, crucible: 900, hardness_block: 1200, sandpaper_pack: 200},
   skills: {polish: metal_specimen, press: furnace_button, wipe: polishing_wheel}, heavy: {hydraulic_press: 800000}}
# family: hospital
- {name: hospital ward, family: hospital, places: [bedside_table, nurse_station, medicine_cart, window_shelf],
   objects: {water_cup: 250, pill_organizer: 150, blood_pressure_cuff: 600, get_well_card: 30, bedpan: 700},
   skills: {unlock: medicine_drawer_lock, wipe: bedside_spill, press: call_button}, heavy: {hospital_bed: 150000}}
- {name: operating theatre, family: hospital, places: [instrument_table, anaesthesia_cart, supply_shelf, scrub_sink],
   objects: {scalpel_tray: 900, suture_kit: 200, sterile_drape: 400, gauze_pack: 100, specimen_cup: 120},
   skills: {unwrap: sterile_drape, press: lamp_button, wipe: instrument_tray}, heavy: {operating_table: 300000}}
- {name: pharmacy counter, family: hospital, places: [counter, medicine_shelf, fridge, pickup_window],
   objects: {prescription_bag: 300, cough_syrup: 450, vitamin_jar: 350, inhaler: 80, first_aid_box: 1000},
   skills: {unscrew: vitamin_jar, unlock: controlled_drug_lock, wipe: counter_glass}, heavy: {pharmacy_robot: 400000}}
- {name: radiology suite, family: hospital, places: [control_desk, patient_table, lead_apron_rack, film_shelf],
   objects: {lead_apron: 4500, contrast_bottle: 600, patient_folder: 300, positioning_pillow: 500, usb_drive: 10},
   skills: {press: scan_button, unscrew: contrast_bottle, wipe: patient_table_surface}, heavy: {mri_magnet: 5000000}}
- {name: elderly care home, family: hospital, places: [armchair, dining_table, activity_shelf, bedside_cabinet],
   objects: {reading_glasses: 40, tea_mug: 300, puzzle_box: 700, knitting_bag: 800, walking_cane: 500},
   skills: {foldsheet: lap_blanket, wipe: dining_spill, unscrew: pill_bottle}, heavy: {recliner_chair: 60000}}
- {name: dental clinic, family: hospital, places: [dental_chair_tray, sterilizer_shelf, reception_desk, xray_cabinet],
   objects: {dental_mirror: 30, impression_tray: 200, mouthwash_bottle: 600, toothbrush_pack: 150, patient_bib: 20},
   skills: {unscrew: mouthwash_bottle, press: sterilizer_button, wipe: chair_tray}, heavy: {dental_chair: 180000}}
- {name: emergency room, family: hospital, places: [triage_desk, crash_cart, stretcher, supply_cabinet],
   objects: {defibrillator_pads: 300, oxygen_mask: 200, splint: 400, ice_pack: 500, blood_sample: 40},
   skills: {unwrap: splint, unlock: supply_cabinet_lock, press: alarm_button}, heavy: {stretcher_frame: 70000}}
# family: hospitality
- {name: restaurant kitchen, family: hospitality, places: [prep_counter, grill_station, pass_shelf, dish_rack, walk_in_shelf],
   objects: {sauce_pot: 2500, plated_dish: 800, knife_roll: 1200, spice_jar: 150, stock_bottle: 1000},
   skills: {wipe: grill_grease, unscrew: spice_jar, polish: sauce_pot}, heavy: {commercial_oven: 250000}}
- {name: cafe, family: hospitality, places: [counter, espresso_bar, window_table, pastry_case],
   objects: {latte: 350, croissant_plate: 250, milk_jug: 900, cake_stand: 1500, sugar_bowl: 300},
   skills: {wipe: window_table_top, polish: milk_jug, press: grinder_button}, heavy: {espresso_machine: 45000}}
- {name: hotel room, family: hospitality, places: [bed, desk, minibar_shelf, luggage_rack, bathroom_counter],
   objects: {room_key: 10, suitcase: 9000, bathrobe: 1200, champagne_bottle: 1600, room_service_tray: 2000},
   skills: {foldsheet: bathrobe, unlock: room_safe_lock, wipe: mirror}, heavy: {king_bed_frame: 120000}}
- {name: hotel lobby, family: hospitality, places: [reception_counter, concierge_desk, luggage_trolley, lounge_table],
   objects: {welcome_drink: 300, guest_folder: 250, umbrella: 700, key_card_box: 400, newspaper: 300},
   skills: {polish: reception_bell, unlock: key_cabinet_lock, press: elevator_button}, heavy: {lobby_sculpture: 500000}}
- {name: bar, family: hospitality, places: [bar_counter, back_shelf, ice_well, booth_table],
   objects: {cocktail_shaker: 500, wine_bottle: 1400, beer_glass: 450, lime_bowl: 600, bottle_opener: 80},
   skills: {polish: beer_glass, unscrew: wine_bottle, wipe: bar_counter_spill}, heavy: {beer_keg: 60000}}
- {name: bakery, family: hospitality, places: [oven_rack, display_counter, proofing_shelf, flour_bench],
   objects: {baguette: 250, cake_box: 1200, baking_tray: 1500, flour_scoop: 200, cookie_jar: 900},
   skills: {unwrap: cake_box, unscrew: cookie_jar, wipe: flour_bench_top}, heavy: {dough_mixer: 180000}}
- {name: banquet hall, family: hospitality, places: [head_table, buffet_line, stage_edge, coat_check],
   objects: {centrepiece: 1800, microphone: 300, gift_box: 900, tablecloth: 1100, name_cards: 100},
   skills: {foldsheet: tablecloth, unwrap: gift_box, polish: serving_urn}, heavy: {dance_floor_panel: 80000}}
# family: factory
- {name: assembly line, family: factory, places: [station_a, station_b, parts_bin, quality_check, output_conveyor],
   objects: {gear_housing: 2500, circuit_module: 300, screw_tray: 900, motor_unit: 4500, cover_plate: 1200},
   skills: {unscrew: cover_plate, press: line_stop, polish: gear_housing}, heavy: {engine_block: 250000}}
- {name: machine shop, family: factory, places: [lathe_bed, milling_table, tool_crib, deburring_bench],
   objects: {workpiece: 3500, drill_bit_case: 800, calipers: 300, coolant_bottle: 1500, chuck_key: 200},
   skills: {polish: workpiece, unscrew: coolant_bottle, press: spindle_stop}, heavy: {cnc_vice: 90000}}
- {name: bottling plant, family: factory, places: [filler_station, capper, labeller, palletizer_table],
   objects: {sample_bottle: 600, cap_box: 1500, label_reel: 2000, crate: 4500, inspection_mirror: 400},
   skills: {unscrew: sample_bottle, press: filler_button, wipe: capper_spill}, heavy: {syrup_tank: 900000}}
- {name: electronics factory, family: factory, places: [pick_and_place, reflow_exit, test_fixture, rework_bench],
   objects: {pcb_panel: 400, stencil: 900, feeder_reel: 700, tray_of_chips: 300, esd_bin: 600},
   skills: {press: fixture_button, wipe: stencil, unlock: component_store_lock}, heavy: {reflow_oven_module: 300000}}
- {name: paint shop, family: factory, places: [spray_booth, drying_rack, mixing_bench, masking_table],
   objects: {paint_gun: 900, masking_tape: 200, paint_tin: 3500, sample_panel: 800, respirator: 500},
   skills: {unscrew: paint_tin, wipe: sample_panel, press: booth_fan_button}, heavy: {car_door: 25000}}
- {name: textile mill, family: factory, places: [spinning_frame, loom_table, dye_vat_edge, inspection_board],
   objects: {yarn_cone: 1200, shuttle: 500, fabric_sample: 150, dye_bottle: 900, bobbin: 200},
   skills: {unscrew: dye_bottle, foldsheet: fabric_sample, press: loom_stop}, heavy: {warp_beam: 400000}}
- {name: food processing plant, family: factory, places: [wash_line, cutting_station, packing_table, cold_room_shelf],
   objects: {vegetable_crate: 5000, sealed_tray: 600, knife_set: 1300, label_gun: 500, sample_bag: 300},
   skills: {wipe: cutting_station_surface, unwrap: sealed_tray, press: conveyor_stop}, heavy: {vat: 700000}}
# family: retail
- {name: supermarket, family: retail, places: [checkout, dairy_fridge, bakery_shelf, produce_stand, customer_service],
   objects: {milk_carton: 1100, cereal_box: 500, banana_bunch: 900, egg_carton: 700, shopping_basket: 800},
   skills: {wipe: spilled_juice, press: checkout_bell, unwrap: bread_pack}, heavy: {pallet_of_water: 800000}}
- {name: clothing store, family: retail, places: [display_table, fitting_room_hook, cash_desk, window_display],
   objects: {folded_sweater: 600, shoe_box: 1200, hanger_bundle: 900, scarf: 200, handbag: 1000},
   skills: {foldsheet: folded_sweater, unlock: security_tag, press: display_light}, heavy: {mannequin_base: 40000}}
- {name: bookstore, family: retail, places: [new_releases_table, shelf, counter, reading_corner],
   objects: {novel: 450, cookbook: 1200, bookmark_stand: 300, gift_card: 10, atlas: 2500},
   skills: {unwrap: novel, wipe: counter_surface, press: till_button}, heavy: {bookcase_unit: 110000}}
- {name: hardware store, family: retail, places: [tool_aisle, paint_counter, key_cutting_desk, garden_shelf],
   objects: {drill: 1800, paint_sample: 200, key_blank: 15, seed_tray: 700, tape_measure: 300},
   skills: {unscrew: paint_sample, press: key_machine_button, unwrap: seed_tray}, heavy: {lawn_mower: 35000}}
- {name: florist, family: retail, places: [flower_bucket_stand, wrapping_table, cooler_shelf, window_ledge],
   objects: {rose_bouquet: 700, potted_orchid: 1500, ribbon_roll: 150, vase: 1200, card_holder: 30},
   skills: {unwrap: rose_bouquet, wipe: wrapping_table_top, polish: vase}, heavy: {flower_cooler: 90000}}
- {name: electronics shop, family: retail, places: [demo_table, counter, storage_shelf, repair_desk],
   objects: {smartphone_box: 600, earbuds: 100, tablet_box: 900, charging_cable: 80, smartwatch: 60},
   skills: {unwrap: smartphone_box, press: demo_button, unlock: display_case_lock}, heavy: {tv_display: 32000}}
# family: school
- {name: classroom, family: school, places: [teacher_desk, student_desk, bookshelf, whiteboard_ledge],
   objects: {textbook: 900, chalk_box: 100, globe: 1200, pencil_case: 250, lunch_box: 700},
   skills: {wipe: whiteboard, unlock: teacher_drawer_lock, press: projector_button}, heavy: {piano_upright: 200000}}
- {name: school library, family: school, places: [return_desk, reading_table, shelf, display_stand],
   objects: {book: 400, magazine_file: 600, headphones: 300, library_card: 5, atlas: 2200},
   skills: {unwrap: new_book, press: scanner_button, wipe: reading_table_top}, heavy: {card_catalogue: 90000}}
- {name: science classroom, family: school, places: [demo_bench, student_bench, specimen_shelf, sink_counter],
   objects: {microscope: 3500, magnet_set: 600, model_skeleton: 2500, safety_goggles: 100, test_tube: 40},
   skills: {wipe: sink_counter_top, unscrew: specimen_jar, press: fume_button}, heavy: {lab_cabinet: 150000}}
- {name: art room, family: school, places: [easel, paint_table, drying_rack, supply_cupboard],
   objects: {paint_palette: 300, brush_jar: 500, clay_block: 2000, canvas: 800, sketch_pad: 350},
   skills: {wipe: paint_table_top, unscrew: paint_pot, unwrap: clay_block}, heavy: {kiln: 180000}}
- {name: gymnasium, family: school, places: [equipment_shelf, bench, coach_table, mat_stack],
   objects: {basketball: 600, stopwatch: 100, whistle: 20, skipping_rope: 250, water_bottle: 700},
   skills: {press: scoreboard_button, wipe: bench_surface, foldsheet: gym_towel}, heavy: {vaulting_box: 60000}}
- {name: kindergarten, family: school, places: [play_mat, craft_table, cubby_shelf, nap_corner],
   objects: {toy_truck: 500, crayon_box: 200, picture_book: 300, building_blocks: 1200, juice_cup: 250},
   skills: {foldsheet: nap_blanket, wipe: craft_table_glue, open: toy_chest}, heavy: {climbing_frame: 90000}}
# family: agriculture
- {name: greenhouse, family: agriculture, places: [potting_bench, seedling_rack, irrigation_panel, harvest_table],
   objects: {seedling_tray: 1500, watering_can: 2000, tomato_basket: 3000, pruning_shears: 300, fertiliser_bag: 4500},
   skills: {unwrap: fertiliser_bag, press: irrigation_button, wipe: glass_pane}, heavy: {soil_pallet: 500000}}
- {name: dairy farm, family: agriculture, places: [milking_station, feed_trough, barn_shelf, cooling_tank_edge],
   objects: {milk_can: 5000, feed_scoop: 600, udder_cream: 300, ear_tag_box: 400, bucket: 1500},
   skills: {unscrew: udder_cream, wipe: milking_cup, press: pump_button}, heavy: {hay_bale: 300000}}
- {name: orchard, family: agriculture, places: [ladder_platform, sorting_table, crate_stack, shed_shelf],
   objects: {apple_crate: 4500, picking_bag: 600, pruning_saw: 800, pear_basket: 3000, bird_net: 900},
   skills: {unwrap: bird_net, wipe: sorting_table_top, polish: apple_crate_label}, heavy: {tractor_trailer: 2000000}}
- {name: vineyard cellar, family: agriculture, places: [barrel_rack, tasting_table, bottling_bench, cork_shelf],
   objects: {wine_bottle: 1300, tasting_glass: 200, cork_bag: 500, hydrometer: 150, label_stack: 300},
   skills: {unscrew: barrel_bung, polish: tasting_glass, wipe: tasting_table_spill}, heavy: {oak_barrel: 250000}}
- {name: beehive yard, family: agriculture, places: [hive_stand, extractor_table, honey_shelf, smoker_bench],
   objects: {honey_frame: 2500, smoker: 900, bee_brush: 100, honey_jar: 500, queen_cage: 30},
   skills: {unscrew: honey_jar, wipe: extractor_table_top, open: hive_lid}, heavy: {honey_extractor: 70000}}
# family: transport
- {name: airport gate, family: transport, places: [check_in_desk, boarding_counter, seating_row, baggage_belt],
   objects: {boarding_pass: 5, carry_on_bag: 7000, passport: 50, duty_free_bag: 1500, neck_pillow: 300},
   skills: {press: gate_button, unwrap: duty_free_bag, unlock: luggage_lock}, heavy: {baggage_cart: 200000}}
- {name: train station, family: transport, places: [ticket_office, platform_bench, kiosk_counter, luggage_locker],
   objects: {ticket_wallet: 80, suitcase: 8000, coffee_cup: 300, timetable_leaflet: 20, lost_umbrella: 600},
   skills: {unlock: luggage_locker_lock, press: help_point_button, wipe: bench_spill}, heavy: {luggage_trolley: 60000}}
- {name: container port, family: transport, places: [quay_edge, inspection_shed_table, crane_cabin_shelf, customs_desk],
   objects: {seal_kit: 400, manifest_folder: 300, radio: 900, sample_crate: 4500, hard_hat: 400},
   skills: {unlock: container_seal, press: crane_stop, open: sample_crate}, heavy: {shipping_container: 2200000}}
- {name: post office, family: transport, places: [service_counter, sorting_shelf, parcel_scale, po_boxes],
   objects: {registered_letter: 40, parcel_box: 2500, stamp_book: 30, packing_tape: 300, postcard_rack: 1500},
   skills: {unwrap: parcel_box, unlock: po_box_lock, press: queue_button}, heavy: {mail_sack_cart: 80000}}
- {name: bus depot, family: transport, places: [maintenance_pit_shelf, dispatch_desk, tyre_rack, wash_bay_shelf],
   objects: {fare_box: 4000, route_sign: 1500, tyre_gauge: 200, wiper_blade: 400, first_aid_kit: 1200},
   skills: {unscrew: hub_cap, wipe: windscreen, press: wash_button}, heavy: {bus_tyre: 90000}}
# family: culture
- {name: museum gallery, family: culture, places: [display_case, plinth, restoration_bench, info_desk],
   objects: {ancient_vase: 2500, coin_tray: 600, audio_guide: 300, catalogue: 900, fossil: 1800},
   skills: {polish: coin_tray, unlock: display_case_lock, wipe: glass_case}, heavy: {marble_statue: 1500000}}
- {name: public library, family: culture, places: [circulation_desk, reading_table, shelf, returns_cart],
   objects: {book: 500, dvd_case: 150, newspaper_holder: 900, laptop: 1400, reading_lamp: 1200},
   skills: {unwrap: new_book, wipe: reading_table_top, press: self_checkout_button}, heavy: {bookshelf_unit: 130000}}
- {name: theatre backstage, family: culture, places: [prop_table, costume_rack, stage_edge, lighting_desk],
   objects: {prop_sword: 900, crown: 400, script: 300, makeup_kit: 700, spotlight_gel: 50},
   skills: {polish: crown, press: curtain_button, foldsheet: cape}, heavy: {stage_platform: 200000}}
- {name: art gallery, family: culture, places: [gallery_wall_shelf, framing_bench, reception_desk, storage_rack],
   objects: {small_painting: 2000, frame: 1500, price_list: 20, catalogue: 800, bubble_wrap_roll: 600},
   skills: {unwrap: small_painting, polish: frame, wipe: reception_desk_top}, heavy: {bronze_sculpture: 400000}}
- {name: archive, family: culture, places: [archive_shelf, reading_desk, scanning_table, climate_cabinet],
   objects: {manuscript_box: 1800, microfilm_reel: 200, magnifier: 300, archive_folder: 500, cotton_gloves: 30},
   skills: {unlock: climate_cabinet_lock, unwrap: manuscript_box, press: scanner_button}, heavy: {map_cabinet: 180000}}
# family: construction
- {name: construction site, family: construction, places: [scaffold_deck, site_office_desk, material_stack, tool_container],
   objects: {hard_hat: 400, drill: 2200, level: 700, brick_sample: 2500, blueprint_tube: 500},
   skills: {unlock: tool_container_lock, press: siren_button, unscrew: scaffold_clamp}, heavy: {steel_beam: 900000}}
- {name: renovation flat, family: construction, places: [stepladder_top, window_frame, floor_tile_stack, paint_tray_stand],
   objects: {paint_roller: 400, tile_cutter: 3000, caulk_gun: 700, sanding_block: 200, light_fixture: 1500},
   skills: {unscrew: light_fixture, wipe: window_frame_paint, unwrap: tile_box}, heavy: {bathtub: 120000}}
- {name: road works, family: construction, places: [barrier_top, van_tailgate, tool_cart, signal_board],
   objects: {warning_lamp: 900, traffic_cone: 2500, shovel: 2000, survey_flag: 150, radio: 800},
   skills: {press: signal_button, wipe: sign_face, unlock: van_lock}, heavy: {asphalt_roller: 3000000}}
- {name: tunnel project, family: construction, places: [segment_rack, control_cabin_desk, grout_station, survey_tripod],
   objects: {laser_target: 500, grout_sample: 1500, gas_meter: 600, bolt_bag: 2000, hard_drive: 300},
   skills: {unscrew: segment_bolt, press: ventilation_button, wipe: laser_lens}, heavy: {segment_ring: 4000000}}
# family: sports and leisure
- {name: swimming pool, family: leisure, places: [lifeguard_chair, poolside_bench, equipment_shed_shelf, kiosk],
   objects: {kickboard: 400, goggles: 100, towel: 700, stopwatch: 120, pool_noodle: 300},
   skills: {foldsheet: towel, press: whistle_button, wipe: poolside_puddle}, heavy: {pool_cover_roll: 150000}}
- {name: tennis club, family: leisure, places: [courtside_bench, pro_shop_counter, ball_machine, locker_shelf],
   objects: {racket: 300, ball_tube: 250, water_bottle: 700, scorebook: 200, grip_tape: 50},
   skills: {unwrap: grip_tape, press: ball_machine_button, unlock: locker_lock}, heavy: {court_roller: 400000}}
- {name: bowling alley, family: leisure, places: [lane_rack, shoe_counter, snack_bar, scoring_desk],
   objects: {bowling_ball: 6500, shoe_pair: 900, soda_cup: 400, score_sheet: 10, towel: 300},
   skills: {polish: bowling_ball, wipe: snack_bar_spill, press: reset_button}, heavy: {pinsetter: 700000}}
- {name: climbing gym, family: leisure, places: [bouldering_mat_edge, gear_counter, chalk_station, rest_bench],
   objects: {harness: 500, chalk_bag: 200, climbing_shoes: 700, belay_device: 150, rope_bag: 3500},
   skills: {wipe: hold_chalk, unlock: gear_locker_lock, press: auto_belay_button}, heavy: {climbing_wall_panel: 90000}}
- {name: camping ground, family: leisure, places: [picnic_table, tent_porch, campfire_ring_edge, car_boot],
   objects: {lantern: 600, cooking_pot: 1500, sleeping_bag: 1800, marshmallow_bag: 200, water_jug: 5000},
   skills: {foldsheet: tarp, unscrew: gas_canister, press: lantern_button}, heavy: {camper_trailer: 1500000}}
- {name: amusement arcade, family: leisure, places: [prize_counter, claw_machine_top, token_desk, snack_stand],
   objects: {plush_toy: 300, token_cup: 400, ticket_roll: 250, candy_jar: 900, game_card: 10},
   skills: {unscrew: candy_jar, press: claw_button, polish: prize_shelf_glass}, heavy: {pinball_machine: 110000}}
