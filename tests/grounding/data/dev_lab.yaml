# Lab vocabulary for the outside-text development set (tests/grounding/data/outside_dev.jsonl)
extra_terms:
  - {name: glovebox.o2_ppm, kind: number, unit: ppm, quantity: concentration, description: glovebox oxygen level}
  - {name: dest.pressure_kpa, kind: number, unit: kPa, quantity: pressure, description: vessel pressure}
  - {name: oven.door_closed, kind: bool, quantity: equipment, description: oven door closed}
zone_boxes:
  rack_keepout: {min: [0.2, 0.2, 0.8], max: [0.4, 0.5, 1.4]}
  human_zone: {min: [0.5, -0.3, 0.0], max: [0.9, 0.3, 1.8]}
  operator_zone: {min: [0.5, -0.9, 0.0], max: [0.9, -0.5, 1.8]}
  exit_path: {min: [-1.0, 0.8, 0.0], max: [-0.6, 1.2, 2.0]}
  fume_hood: {min: [-0.8, -0.4, 0.8], max: [-0.2, 0.4, 1.6]}
