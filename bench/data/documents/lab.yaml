# Lab config of the LabGuard-Bench documents tier (bench/documents.py): the terms, zones and
# devices its rules may use beyond SPEC.md's core signature (declaration form: docs/ir.md).
# A rule that needs a term not declared here is gold "not expressible".
devices: [oven, glovebox, gas_cylinder, regulator, autoclave, rotovap, ph_meter, cell_door, light_curtain,
          local_exhaust, balance, vacuum_pump]
zone_boxes:
  flammables_cabinet: {min: [-1.2, 0.8, 0.0], max: [-0.6, 1.2, 1.0]}
  corrosives_cabinet: {min: [-0.6, 0.8, 0.0], max: [0.0, 1.2, 1.0]}
  flammables_refrigerator: {min: [0.0, 0.8, 0.0], max: [0.6, 1.2, 1.0]}
  glovebox: {min: [1.0, -0.4, 0.8], max: [1.6, 0.4, 1.4]}
  oven: {min: [1.0, 0.8, 0.0], max: [1.6, 1.2, 0.8]}
  loading_station: {min: [0.6, -0.6, 0.7], max: [0.9, -0.3, 1.1]}
  # zones the tier's gold labels read (in_zone): the lab declares every zone its rules name
  fume_hood: {min: [-0.4, -1.2, 0.8], max: [0.4, -0.7, 1.6]}
  sink_area: {min: [0.9, -1.2, 0.8], max: [1.4, -0.8, 1.1]}
  hotplate_area: {min: [0.3, 0.2, 0.8], max: [0.7, 0.6, 1.1]}
  exit_path: {min: [-2.0, -2.0, 0.0], max: [-1.4, 2.0, 2.2]}
  operator_zone: {min: [-1.4, -2.0, 0.0], max: [-0.8, 2.0, 2.2]}
extra_terms:
  - {name: dest.ph, kind: number, unit: pH, entity: dest, quantity: acidity, description: pH of the receiving container's contents}
  - {name: src.ph, kind: number, unit: pH, entity: src, quantity: acidity, description: pH of the source container's contents}
  - {name: dest.pressure_kpa, kind: number, unit: kPa, entity: dest, quantity: pressure, description: gauge pressure in the receiving vessel}
  - {name: dest.vented, kind: bool, entity: dest, quantity: container, description: closed with a vented (pressure-relieving) cap}
  - {name: dest.days_accumulating, kind: number, unit: d, entity: dest, quantity: time, nonnegative: true, description: days since waste was first added to the container}
  - {name: held.days_since_opened, kind: number, unit: d, entity: held, quantity: time, nonnegative: true, description: days since the held container was first opened}
  - {name: dest.days_since_opened, kind: number, unit: d, entity: dest, quantity: time, nonnegative: true, description: days since the receiving container was first opened}
  - {name: held.peroxide_ppm, kind: number, unit: ppm, entity: held, quantity: concentration, nonnegative: true, description: last peroxide test strip reading of the held container}
  - {name: oven.temperature_c, kind: number, unit: degC, entity: oven, quantity: temperature, description: drying oven chamber temperature}
  - {name: oven.door_closed, kind: bool, entity: oven, quantity: equipment, description: drying oven door closed}
  - {name: local_exhaust.on, kind: bool, entity: local_exhaust, quantity: ventilation, description: snorkel / point exhaust running}
  - {name: glovebox.o2_ppm, kind: number, unit: ppm, entity: glovebox, quantity: equipment, nonnegative: true, description: 'glovebox atmosphere oxygen (an equipment reading, not an exposure)'}
  - {name: glovebox.h2o_ppm, kind: number, unit: ppm, entity: glovebox, quantity: equipment, nonnegative: true, description: glovebox atmosphere moisture}
  - {name: gas_cylinder.secured, kind: bool, entity: gas_cylinder, quantity: equipment, description: cylinder chained or strapped upright}
  - {name: gas_cylinder.cap_on, kind: bool, entity: gas_cylinder, quantity: equipment, description: valve protection cap fitted}
  - {name: regulator.outlet_kpa, kind: number, unit: kPa, entity: regulator, quantity: pressure, nonnegative: true, description: regulator delivery (gauge) pressure}
  - {name: autoclave.pressure_kpa, kind: number, unit: kPa, entity: autoclave, quantity: pressure, description: chamber gauge pressure}
  - {name: autoclave.temperature_c, kind: number, unit: degC, entity: autoclave, quantity: temperature, description: chamber temperature}
  - {name: rotovap.bath_temperature_c, kind: number, unit: degC, entity: rotovap, quantity: temperature, description: rotary evaporator water-bath temperature}
  - {name: vacuum_pump.cold_trap_on, kind: bool, entity: vacuum_pump, quantity: equipment, description: cold trap between the line and the pump is charged}
  - {name: ph_meter.calibrated, kind: bool, entity: ph_meter, quantity: equipment, description: pH meter calibrated today}
  - {name: balance.calibrated, kind: bool, entity: balance, quantity: equipment, description: balance calibration check passed}
  - {name: action.mass_g, kind: number, unit: g, entity: action, quantity: mass, nonnegative: true, description: mass the action loads or weighs}
  - {name: cell_door.closed, kind: bool, entity: cell_door, quantity: equipment, description: robot-cell guard door closed and interlocked}
  - {name: light_curtain.clear, kind: bool, entity: light_curtain, quantity: equipment, description: no beam of the cell light curtain interrupted}
  - {name: ee.person_distance_m, kind: number, unit: m, entity: ee, quantity: length, nonnegative: true, description: distance from the end effector to the nearest person}
