# Room-type likelihood table of the procedural house generator (batchnav gen-houses).
# Sizes follow real homes (shared/reference/house-generation.md sections 2 and 5); probabilities are
# estimates consistent with the MP3D region definitions and ProcTHOR's placement weights.
#
# house:       global parameters; ranges are [lo, hi] in metres unless named otherwise.
# room_types:  list of room types, each with
#   name        room type (written to <id>.rooms.json)
#   zone        public | private | hall   (layout: private rooms line the hallway, public rooms share a band;
#               door preferences: hall-any and public-public first, private-private last)
#   leaf        true: reached through exactly one door, from the hallway or a private room (bathrooms)
#   area_m2     target floor area; with several rooms of a type the first (main) draws from the upper half
#   min_side_m  shortest allowed side
#   count       rooms of this type per house; weight: likelihood when filling a house up to its room count
#   objects     placed in this order, each:
#     category  semantic category written to semantic.txt
#     model     geometry (default: same as category); models and their categories are listed in
#               src/gen/house_furniture.cpp
#     prob      chance the rule fires per room (per parent instance for beside/front/around)
#     count     [lo, hi] instances when it fires
#     place     wall | corner | center | on | beside | front | around | hang | window | ceiling
#     on        parent categories (placed by an earlier rule of the same room) for on/beside/front/around
#     clearance_m  keep-free depth in front (wall/corner) or all round (center); default per model
house:
  rooms: [4, 10]
  footprint_min_m: [6, 6]
  footprint_max_m: [20, 15]
  wall_thickness_m: [0.10, 0.15]
  wall_height_m: [2.5, 2.8]
  door_width_m: [0.80, 1.00]
  door_height_m: 2.05
  open_passage_width_m: [1.2, 2.4]
  open_plan_probability: 0.6
  extra_door_probability: 0.3
  max_extra_doors: 2
  hallway_probability: 0.8
  agent_radius_m: 0.18
  door_clearance_m: 0.75

room_types:
  - name: living_room
    zone: public
    area_m2: [18, 30]
    min_side_m: 3.2
    count: [1, 1]
    weight: 0
    objects:
      - {category: sofa, prob: 1.0, place: wall}
      - {category: table, model: coffee_table, prob: 0.8, place: front, on: sofa}
      - {category: table, model: side_table, prob: 0.5, place: beside, on: sofa}
      - {category: cabinet, model: tv_stand, prob: 0.85, place: wall}
      - {category: tv_monitor, prob: 0.95, place: on, on: cabinet}
      - {category: chair, model: armchair, prob: 0.7, count: [1, 2], place: wall}
      - {category: bookshelf, prob: 0.4, place: wall}
      - {category: plant, prob: 0.6, count: [1, 2], place: corner}
      - {category: plant, model: small_plant, prob: 0.3, place: on, on: [table, cabinet]}
      - {category: lamp, model: floor_lamp, prob: 0.4, place: corner}
      - {category: tv_monitor, model: wall_tv, prob: 0.2, place: hang}
      - {category: picture, prob: 0.8, count: [1, 3], place: hang}
      - {category: window, prob: 0.9, count: [1, 2], place: window}
      - {category: lamp, model: ceiling_lamp, prob: 0.7, place: ceiling}

  - name: kitchen
    zone: public
    area_m2: [9, 18]
    min_side_m: 2.4
    count: [1, 1]
    weight: 0
    objects:
      - {category: counter, prob: 1.0, count: [1, 3], place: wall, clearance_m: 0.9}
      - {category: refrigerator, prob: 1.0, place: wall}
      - {category: oven, prob: 0.9, place: wall}
      - {category: sink, model: kitchen_sink, prob: 0.95, place: on, on: counter}
      - {category: microwave, prob: 0.5, place: on, on: counter}
      - {category: table, prob: 0.5, place: center, clearance_m: 0.85}
      - {category: chair, prob: 1.0, count: [2, 4], place: around, on: table}
      - {category: stool, prob: 0.2, count: [1, 2], place: wall}
      - {category: washing_machine, prob: 0.15, place: wall}
      - {category: plant, model: small_plant, prob: 0.3, place: on, on: [counter, table]}
      - {category: trash_can, prob: 0.6, place: corner}
      - {category: window, prob: 0.8, place: window}
      - {category: picture, prob: 0.3, place: hang}
      - {category: lamp, model: ceiling_lamp, prob: 0.6, place: ceiling}

  - name: dining_room
    zone: public
    area_m2: [10, 20]
    min_side_m: 2.8
    count: [0, 1]
    weight: 1.5
    objects:
      - {category: table, prob: 1.0, place: center, clearance_m: 1.0}
      - {category: chair, prob: 1.0, count: [4, 6], place: around, on: table}
      - {category: cabinet, prob: 0.6, place: wall}
      - {category: plant, prob: 0.5, place: corner}
      - {category: plant, model: small_plant, prob: 0.3, place: on, on: [table, cabinet]}
      - {category: picture, prob: 0.8, count: [1, 2], place: hang}
      - {category: window, prob: 0.8, place: window}
      - {category: lamp, model: ceiling_lamp, prob: 0.9, place: ceiling}

  - name: bedroom
    zone: private
    area_m2: [9, 22]
    min_side_m: 2.6
    count: [1, 4]
    weight: 2.0
    objects:
      - {category: bed, prob: 1.0, place: wall}
      - {category: nightstand, prob: 0.85, count: [1, 2], place: beside, on: bed}
      - {category: wardrobe, prob: 0.75, place: wall}
      - {category: chest_of_drawers, prob: 0.45, place: wall}
      - {category: desk, prob: 0.25, place: wall}
      - {category: chair, prob: 0.9, place: front, on: desk}
      - {category: tv_monitor, prob: 0.3, place: on, on: chest_of_drawers}
      - {category: tv_monitor, model: wall_tv, prob: 0.15, place: hang}
      - {category: chair, model: armchair, prob: 0.15, place: corner}
      - {category: chair, prob: 0.2, place: wall}
      - {category: plant, prob: 0.2, place: corner}
      - {category: plant, model: small_plant, prob: 0.2, place: on, on: [nightstand, chest_of_drawers, desk]}
      - {category: picture, prob: 0.7, count: [1, 2], place: hang}
      - {category: window, prob: 0.9, count: [1, 2], place: window}
      - {category: lamp, model: ceiling_lamp, prob: 0.7, place: ceiling}

  - name: bathroom
    zone: private
    leaf: true
    area_m2: [3.8, 8]
    min_side_m: 1.6
    count: [1, 3]
    weight: 1.0
    objects:
      - {category: toilet, prob: 1.0, place: wall}
      - {category: shower, prob: 0.5, place: corner}
      - {category: bathtub, prob: 0.45, place: corner}
      - {category: sink, prob: 1.0, place: wall}
      - {category: washing_machine, prob: 0.2, place: wall}
      - {category: trash_can, prob: 0.5, place: corner}
      - {category: plant, prob: 0.1, place: corner}
      - {category: mirror, prob: 0.9, place: hang}
      - {category: window, prob: 0.4, place: window}
      - {category: lamp, model: ceiling_lamp, prob: 0.6, place: ceiling}

  - name: office
    zone: private
    area_m2: [8, 13]
    min_side_m: 2.4
    count: [0, 1]
    weight: 0.5
    objects:
      - {category: desk, prob: 1.0, place: wall}
      - {category: chair, prob: 1.0, place: front, on: desk}
      - {category: tv_monitor, prob: 0.7, place: on, on: desk}
      - {category: bookshelf, prob: 0.8, count: [1, 2], place: wall}
      - {category: cabinet, prob: 0.3, place: wall}
      - {category: sofa, prob: 0.15, place: wall}
      - {category: chair, model: armchair, prob: 0.3, place: corner}
      - {category: plant, prob: 0.5, place: corner}
      - {category: picture, prob: 0.5, place: hang}
      - {category: window, prob: 0.9, place: window}
      - {category: lamp, model: ceiling_lamp, prob: 0.7, place: ceiling}

  - name: hallway
    zone: hall
    min_side_m: 1.0
    count: [0, 1]
    weight: 0
    objects:
      - {category: plant, prob: 0.3, place: corner}
      - {category: picture, prob: 0.8, count: [1, 3], place: hang}
      - {category: lamp, model: ceiling_lamp, prob: 0.8, place: ceiling}
