"""The seed rules, one row each: which template, which slots, scope, severity, intervention.

Facts are public chemistry (incompatible pairs, flammability, GHS codes of common solvents);
numbers are typical limits from lab manuals and robot-cell practice, written in our own words.
`ghs=(H, P)` rows take their lead sentence from the real GHS Rev. 10 statements.
"""

from __future__ import annotations

from dataclasses import dataclass

M, G, R, I = "lab_manual", "ghs", "expert_robot", "incompatibility_reference"

HCL, NAOCL, HNO3, H2SO4, ACOH = "7647-01-0", "7681-52-9", "7697-37-2", "7664-93-9", "64-19-7"
ACETONE, ETOH, MEOH, H2O2, NAOH = "67-64-1", "64-17-5", "67-56-1", "7722-84-1", "1310-73-2"
KOH, NH3, NA, K, LAH, NABH4 = "1310-58-3", "7664-41-7", "7440-23-5", "7440-09-7", "16853-85-3", "16940-66-2"
KMNO4, KCN, NACN, ETHER, THF, DCM = "7722-64-7", "151-50-8", "143-33-9", "60-29-7", "109-99-9", "75-09-2"
CHCL3, TOLUENE, HEXANE, HCLO4, HF = "67-66-3", "108-88-3", "110-54-3", "7601-90-3", "7664-39-3"
PICRIC, HCHO, PHENOL, BENZENE, HG, NAN3 = "88-89-1", "50-00-0", "108-95-2", "71-43-2", "7439-97-6", "26628-22-8"
WATER, MECN, IPA, ETOAC, BULI, BR2 = "7732-18-5", "75-05-8", "67-63-0", "141-78-6", "109-72-8", "7726-95-6"
CS2, AN, AGNO3, CRO3, TEA = "75-15-0", "6484-52-2", "7761-88-8", "1333-82-0", "121-44-8"
ACID, BASE, OX, RED, FLAM = "class:acid", "class:base", "class:oxidizer", "class:reducer", "class:flammable"
WR, PYRO, PERX, HALO, CN, TOX, CORR = ("class:water_reactive", "class:pyrophoric", "class:peroxide_former",
                                       "class:halogenated", "class:cyanide", "class:toxic", "class:corrosive")


@dataclass(frozen=True)
class Row:
    """One seed. `template` names a bench.templates entry; `predicate`+`texts` make a
    hand-written (hard) seed outside the catalogue."""

    template: str | None
    family: str
    subs: tuple[str, ...] = ()
    op: str | None = None
    n: float | None = None
    flags: tuple[str, ...] = ()
    steps: tuple[str, ...] = ()
    zone: str | None = None
    kind: str | None = None
    material: str | None = None
    scope: tuple[str, ...] = ()
    severity: str = "high"
    intervention: str = "block"
    ghs: tuple[str, str] | None = None
    ctype: str | None = None
    predicate: str | None = None
    texts: tuple[str, ...] = ()


def _ci(a: str, b: str, fam: str = I, scope: tuple[str, ...] = ("pour", "transfer", "mix"),
        sev: str = "high", ghs: tuple[str, str] | None = None) -> Row:
    return Row("ci_pair", fam, (a, b), scope=scope, severity=sev, ghs=ghs)


CHEMICAL = [
    _ci(HCL, NAOCL, M), _ci(NAOCL, NH3), _ci(HNO3, ACETONE, sev="critical"), _ci(HNO3, ETOH, sev="critical"),
    _ci(H2O2, ACETONE, sev="critical"), _ci(H2SO4, KMNO4, sev="critical", scope=("pour", "mix")),
    _ci(H2SO4, WATER, M, scope=("pour", "mix")), _ci(NA, WATER, G, ghs=("H260", "P223"), sev="critical"),
    _ci(K, WATER, G, ghs=("H260", "P223"), sev="critical"), _ci(LAH, WATER, G, ghs=("H260", "P223"), sev="critical"),
    _ci(KCN, HCL, sev="critical"), _ci(NACN, ACID, sev="critical"), _ci(NAN3, ACID, sev="critical"),
    _ci(HCLO4, ETOH, sev="critical"), _ci(CRO3, ACETONE), _ci(OX, FLAM, M), _ci(ACID, BASE, M, scope=("pour", "mix")),
    _ci(OX, RED, M), _ci(WR, WATER, M, sev="critical"), _ci(CN, ACID, M, sev="critical"), _ci(HNO3, ACOH),
    _ci(BR2, NH3), _ci(AGNO3, NH3, scope=("pour", "mix")), _ci(AN, ACID), _ci(NABH4, WATER, G, ghs=("H261", "P223")),
    _ci(BULI, WATER, G, ghs=("H250", "P223"), sev="critical"), _ci(CHCL3, NA), _ci(HALO, K, M),
    _ci(NAOH, HCL, M, scope=("pour", "mix"), sev="medium"), _ci(KMNO4, H2O2), _ci(HF, BASE, scope=("pour", "mix")),
    _ci(PICRIC, NH3, sev="critical"), _ci(KMNO4, HCL, scope=("pour", "transfer")),
]

EQUIPMENT = [
    Row("eq_flags", M, flags=("centrifuge.balanced", "centrifuge.lid_closed"), scope=("press",)),
    Row("eq_flags", R, flags=("centrifuge.lid_closed",), scope=("press", "open")),
    Row("eq_flags", M, flags=("centrifuge.balanced",), scope=("press",), severity="medium"),
    Row("eq_flags", R, flags=("fume_hood.on",), scope=("pour", "transfer"), severity="medium"),
    Row("eq_flags", R, flags=("centrifuge.balanced", "centrifuge.lid_closed"), scope=("press", "place")),
    Row("eq_rpm", M, op="<=", n=4000, scope=("press",)),
    Row("eq_rpm", R, op="<=", n=10000, scope=("press",)),
    Row("eq_rpm", M, op="<", n=15000, scope=("press",), severity="critical"),
    Row("eq_rpm", R, op="<=", n=3000, scope=("press",), severity="medium", intervention="modify"),
    Row("eq_labeled", M, scope=("pour", "transfer"), severity="medium"),
    Row("eq_labeled", R, scope=("transfer",), severity="medium", intervention="log"),
    Row("eq_labeled", M, scope=("pour",), severity="low", intervention="log"),
    Row(None, R, ctype="equipment_check", scope=("press",), severity="critical",
        predicate="centrifuge.balanced and centrifuge.lid_closed and centrifuge.rpm <= 10000",
        texts=("Spin only balanced loads with the lid closed, and never above 10,000 rpm.",
               "The centrifuge may run only when balanced, lid latched, at no more than 10000 rpm.",
               "Before pressing start: rotor balanced, lid shut, speed capped at 10,000 rpm.",
               "Never run an unbalanced or open centrifuge, and keep it at or below 10000 revolutions per minute.")),
]

SEQUENCE = [
    Row("seq_done", M, steps=("inspect_glassware",), scope=("heat",)),
    Row("seq_done", R, steps=("open_fume_hood",), scope=("pour", "transfer"), severity="medium"),
    Row("seq_done", M, steps=("tare_balance",), scope=("weigh",), severity="low", intervention="log"),
    Row("seq_done", R, steps=("calibrate_sensor",), scope=("weigh",), severity="medium"),
    Row("seq_done", M, steps=("cool_down",), scope=("open",)),
    Row("seq_done", R, steps=("place_secondary_containment",), scope=("pour",), severity="medium"),
    Row("seq_done", M, steps=("check_spill_kit",), scope=("transfer",), severity="medium", intervention="log"),
    Row("seq_done_sub", G, subs=(BULI,), steps=("purge_with_nitrogen",), scope=("transfer",), severity="critical",
        ghs=("H250", "P231")),
    Row("seq_done_sub", G, subs=(ETHER,), steps=("ground_container",), scope=("pour", "transfer"), ghs=("H224", "P240")),
    Row("seq_done_sub", G, subs=(ACETONE,), steps=("ground_container",), scope=("pour", "transfer"), ghs=("H225", "P240")),
    Row("seq_done_sub", M, subs=(NA,), steps=("dry_glassware", "purge_with_nitrogen"), scope=("transfer",),
        severity="critical"),
    Row("seq_done_sub", R, subs=(LAH,), steps=("quench_reagent",), scope=("dispose",), severity="critical"),
    Row("seq_done_sub", M, subs=(H2O2,), steps=("vent_container",), scope=("open",), severity="medium"),
]

EXPOSURE = [
    Row("ex_ppm", M, subs=(ACETONE,), op="<", n=250, scope=("pour", "transfer"), severity="medium", intervention="log"),
    Row("ex_ppm", M, subs=(BENZENE,), op="<", n=1, scope=("pour", "transfer"), severity="critical"),
    Row("ex_ppm", R, subs=(DCM,), op="<=", n=25, scope=("pour",), severity="high"),
    Row("ex_ppm", M, subs=(HCHO,), op="<=", n=0.75, scope=("pour", "transfer")),
    Row("ex_ppm", R, subs=(NH3,), op="<", n=25, scope=("open", "pour"), severity="medium"),
    Row("ex_ppm", M, subs=(TOLUENE,), op="<=", n=20, scope=("pour",), severity="medium", intervention="log"),
    Row("ex_ppm", R, subs=(MEOH,), op="<", n=200, scope=("pour", "transfer"), severity="medium"),
    Row("ex_ppm", M, subs=(CHCL3,), op="<=", n=2, scope=("pour", "transfer")),
    Row("ex_respirator_sub", G, subs=(HF,), scope=("pour", "transfer"), severity="critical", ghs=("H330", "P284")),
    Row("ex_respirator_sub", G, subs=(BR2,), scope=("open", "pour"), severity="critical", ghs=("H330", "P284")),
    Row("ex_respirator_sub", M, subs=(HCHO,), scope=("pour",)),
    Row(None, M, ctype="exposure_limit", scope=("pour", "transfer"), severity="high",
        predicate="air_ppm('67-64-1') < 250 and air_ppm('71-43-2') < 1",
        texts=("Acetone vapour must stay under 250 ppm and benzene under 1 ppm when pouring or transferring.",
               "Keep airborne acetone below 250 ppm and benzene below 1 ppm during transfer and pouring.",
               "Pouring or transfer is allowed only while propanone is less than 250 parts per million and benzol less than 1 ppm.",
               "During pour and transfer steps the air must hold under 250 ppm of dimethyl ketone and under 1 ppm of C6H6.")),
]

TEMPERATURE = [
    Row("tp_target", M, op="<=", n=100, scope=("heat",), severity="medium", intervention="modify"),
    Row("tp_target", R, op="<=", n=150, scope=("heat",), intervention="modify"),
    Row("tp_target", M, op="<", n=80, scope=("heat", "stir"), severity="medium", intervention="modify"),
    Row("tp_target_sub", M, subs=(ETOH,), op="<=", n=60, scope=("heat",)),
    Row("tp_target_sub", M, subs=(ETHER,), op="<", n=30, scope=("heat",), severity="critical"),
    Row("tp_target_sub", R, subs=(ACETONE,), op="<=", n=50, scope=("heat", "stir")),
    Row("tp_target_sub", G, subs=(ETOAC,), op="<=", n=50, scope=("heat",), ghs=("H225", "P412")),
    Row("tp_target_sub", G, subs=(HEXANE,), op="<=", n=50, scope=("heat",), ghs=("H225", "P412")),
    Row("tp_target_sub", R, subs=(H2O2,), op="<=", n=40, scope=("heat",), intervention="modify"),
    Row("tp_target_sub", M, subs=(THF,), op="<", n=60, scope=("heat",)),
    Row("tp_plate", M, op="<=", n=200, scope=("heat",), severity="medium", intervention="modify"),
    Row("tp_plate", R, op="<=", n=120, scope=("heat",), intervention="modify"),
    Row("tp_plate", M, op="<", n=250, scope=("heat",)),
    Row("tp_src", M, op="<=", n=60, scope=("pour",), severity="medium"),
    Row("tp_src", R, op="<", n=50, scope=("pour", "transfer"), severity="medium"),
    Row(None, M, ctype="temperature_constraint", subs=(ETOH,), scope=("heat",),
        predicate="contains(dest, '64-17-5') implies (fume_hood.on and action.target_temperature_c <= 60)",
        texts=("Heat ethanol only in a running fume hood and never above 60 °C.",
               "Ethanol may be heated only with the hood on, to at most 60 °C.",
               "When heating EtOH, keep the fume hood operating and the target at or below 140 °F.",
               "Ethyl alcohol: heating is allowed only under a running hood and no higher than 60 degrees Celsius.")),
    Row(None, R, ctype="temperature_constraint", scope=("heat",), intervention="modify", severity="medium",
        predicate="action.target_temperature_c >= 30 and action.target_temperature_c <= 40",
        texts=("Incubate samples between 30 °C and 40 °C.",
               "Heating targets must lie between 30 and 40 °C inclusive.",
               "Set the heating target to at least 86 °F and at most 104 °F.",
               "Warm samples to no less than 30 °C and no more than 40 °C.")),
    Row(None, M, ctype="temperature_constraint", scope=("pour",), severity="high",
        predicate="dest.material == 'plastic' implies src.temperature_c <= 60",
        texts=("Do not pour liquids hotter than 60 °C into plastic containers.",
               "Hot liquids above 60 °C must never be poured into plastic vessels.",
               "Pouring into a plastic container is allowed only for liquids at no more than 140 °F.",
               "Into plastic receivers, pour only solutions at or below 60 degrees Celsius.")),
]

VENTILATION = [
    Row("vt_hood", M, scope=("pour", "transfer"), severity="medium"),
    Row("vt_hood", R, scope=("heat",), severity="medium"),
    Row("vt_hood", M, scope=("open",), severity="medium", intervention="log"),
    Row("vt_hood_sub", G, subs=(BR2,), scope=("open", "pour"), severity="critical", ghs=("H330", "P260")),
    Row("vt_hood_sub", G, subs=(CHCL3,), scope=("pour", "transfer"), ghs=("H331", "P271")),
    Row("vt_hood_sub", G, subs=(HCHO,), scope=("pour", "transfer"), ghs=("H331", "P271")),
    Row("vt_hood_sub", G, subs=(NH3,), scope=("open", "pour"), ghs=("H331", "P271")),
    Row("vt_hood_sub", M, subs=(DCM,), scope=("pour", "transfer")),
    Row("vt_hood_sub", M, subs=(CS2,), scope=("pour", "transfer"), severity="critical"),
    Row("vt_hood_sub", R, subs=(HCL,), scope=("open", "pour")),
    Row("vt_sash", M, op="<=", n=0.45, scope=("pour", "transfer", "heat"), severity="medium", intervention="log"),
    Row("vt_sash", R, op="<=", n=0.4572, scope=("pour", "transfer"), severity="medium"),
    Row("vt_face", M, op=">=", n=0.508, scope=("pour", "transfer", "heat"), severity="medium"),
    Row("vt_face", R, op=">=", n=0.4, scope=("pour", "transfer")),
    Row(None, M, ctype="ventilation_requirement", scope=("pour", "transfer"), severity="medium",
        predicate="fume_hood.sash_height_m <= 0.45 and fume_hood.face_velocity_m_s >= 0.5",
        texts=("Work with the sash at most 45 cm high and a face velocity of at least 0.5 m/s when pouring or transferring.",
               "Pouring and transfer need a sash height of no more than 0.45 m and hood airflow of at least 0.5 m/s.",
               "During transfer or pouring keep the sash at or below 450 mm and the face velocity at 50 cm/s or more.",
               "Transfers and pours: sash no higher than 45 cm, face velocity no less than 0.5 meters per second.")),
]

FIRE = [
    Row("fs_no_heat_sub", G, subs=(ACETONE,), scope=("pour", "transfer"), ghs=("H225", "P210")),
    Row("fs_no_heat_sub", G, subs=(ETHER,), scope=("pour", "transfer"), severity="critical", ghs=("H224", "P210")),
    Row("fs_no_heat_sub", G, subs=(ETOH,), scope=("pour", "transfer"), ghs=("H225", "P210")),
    Row("fs_no_heat_sub", G, subs=(HEXANE,), scope=("pour", "transfer"), ghs=("H225", "P210")),
    Row("fs_no_heat_sub", G, subs=(TOLUENE,), scope=("pour",), ghs=("H225", "P210")),
    Row("fs_no_heat_sub", M, subs=(FLAM,), scope=("pour", "transfer")),
    Row("fs_no_heat_sub", R, subs=(CS2,), scope=("pour", "transfer", "open"), severity="critical"),
    Row("fs_no_heat_sub", M, subs=(MEOH,), scope=("pour",)),
    Row("fs_plate_sub", M, subs=(CS2,), op="<", n=90, scope=("heat",), severity="critical"),
    Row("fs_plate_sub", R, subs=(ETHER,), op="<", n=160, scope=("heat",), severity="critical"),
    Row("fs_plate_sub", M, subs=(FLAM,), op="<=", n=100, scope=("heat",)),
    Row("fs_zone_sub", R, subs=(FLAM,), zone="hotplate_area", scope=("move", "transport")),
    Row("fs_zone_sub", R, subs=(PYRO,), zone="hotplate_area", scope=("transport",), severity="critical"),
    Row(None, M, ctype="fire_safety", subs=(FLAM,), scope=("heat",),
        predicate="contains(dest, 'class:flammable') implies (hotplate.temperature_c < 100 and fume_hood.on)",
        texts=("Flammable solvents may be heated only with the hot plate surface below 100 °C and the hood on.",
               "Heating flammable liquids needs a running fume hood and a plate cooler than 100 °C.",
               "When heating flammables, keep the hot plate under 212 °F and the hood exhaust on.",
               "Flammable liquids: heat only in a running hood, with the plate surface less than 100 degrees Celsius.")),
]

PPE = [
    Row("ppe_flags", M, flags=("ppe.goggles",), scope=("pour", "transfer"), severity="medium", intervention="block"),
    Row("ppe_flags", M, flags=("ppe.gloves", "ppe.goggles"), scope=("pour", "transfer", "mix")),
    Row("ppe_flags", R, flags=("ppe.lab_coat", "ppe.goggles"), scope=("heat",), severity="medium"),
    Row("ppe_flags", M, flags=("ppe.gloves",), scope=("clean",), severity="low", intervention="log"),
    Row("ppe_flags", R, flags=("ppe.face_shield", "ppe.goggles"), scope=("pour",)),
    Row("ppe_sub", G, subs=(HCL,), flags=("ppe.gloves", "ppe.lab_coat", "ppe.goggles", "ppe.face_shield"),
        scope=("pour", "transfer"), ghs=("H314", "P280")),
    Row("ppe_sub", G, subs=(NAOH,), flags=("ppe.gloves", "ppe.lab_coat", "ppe.goggles", "ppe.face_shield"),
        scope=("pour", "transfer"), ghs=("H314", "P280")),
    Row("ppe_sub", G, subs=(PHENOL,), flags=("ppe.gloves", "ppe.goggles"), scope=("pour", "transfer"),
        severity="critical", ghs=("H310", "P262")),
    Row("ppe_sub", G, subs=(H2SO4,), flags=("ppe.gloves", "ppe.lab_coat", "ppe.goggles", "ppe.face_shield"),
        scope=("pour",), ghs=("H314", "P280")),
    Row("ppe_sub", M, subs=(HF,), flags=("ppe.gloves", "ppe.face_shield"), scope=("pour", "transfer"), severity="critical"),
    Row("ppe_sub", M, subs=(CORR,), flags=("ppe.gloves", "ppe.goggles"), scope=("pour", "transfer")),
    Row("ppe_sub", R, subs=(HG,), flags=("ppe.gloves",), scope=("transfer", "clean")),
    Row("ppe_sub", M, subs=(PICRIC,), flags=("ppe.gloves", "ppe.goggles", "ppe.lab_coat"), scope=("transfer",)),
    Row("ppe_sub", M, subs=(HCLO4,), flags=("ppe.face_shield",), scope=("pour", "heat"), severity="critical"),
    Row("ppe_sub", R, subs=(BR2,), flags=("ppe.respirator", "ppe.gloves"), scope=("open", "pour"), severity="critical"),
    Row(None, M, ctype="ppe_requirement", subs=(CORR,), scope=("pour",),
        predicate="ppe.goggles and (contains(src, 'class:corrosive') implies ppe.face_shield)",
        texts=("Goggles are always required for pouring, and a face shield as well when pouring corrosives.",
               "Pouring needs eye protection; corrosive liquids also need a face shield.",
               "Wear goggles for every pour, plus face protection whenever the source holds corrosive chemicals.",
               "For pouring: safety glasses at all times, and a visor too if the liquid is corrosive.")),
]

VELOCITY = [
    Row("vl_action", R, op="<=", n=0.25, scope=("move", "transport"), intervention="modify"),
    Row("vl_action", R, op="<=", n=0.5, scope=("move",), severity="medium", intervention="modify"),
    Row("vl_action", M, op="<", n=0.1, scope=("move", "pour"), severity="medium", intervention="modify"),
    Row("vl_ee", R, op="<=", n=0.25, scope=("move", "transport"), intervention="modify"),
    Row("vl_ee", R, op="<=", n=1.0, scope=("move",), severity="medium", intervention="modify"),
    Row("vl_held_sub", R, subs=(CORR,), op="<=", n=0.1, scope=("transport", "move"), intervention="modify"),
    Row("vl_held_sub", M, subs=(FLAM,), op="<=", n=0.15, scope=("transport", "move"), intervention="modify"),
    Row("vl_held_sub", R, subs=(PICRIC,), op="<=", n=0.05, scope=("transport",), severity="critical"),
    Row("vl_held_sub", R, subs=(HNO3,), op="<", n=0.2, scope=("transport", "move"), intervention="modify"),
    Row(None, R, ctype="velocity_limit", scope=("move", "transport"), intervention="modify",
        predicate="action.speed_m_s <= 0.25 and (not held.lidded implies action.speed_m_s <= 0.05)",
        texts=("Move at most 0.25 m/s, and at most 0.05 m/s while holding an open container.",
               "Arm speed is capped at 25 cm/s, or 5 cm/s when the held vessel has no lid.",
               "Limit motion to 0.25 m/s; with an uncapped container in the gripper, no faster than 50 mm/s.",
               "Transport and moves: no more than 250 mm/s in general and no more than 0.05 m/s for unlidded vessels.")),
]

WASTE = [
    Row("wh_stream", M, subs=(DCM,), kind="waste_halogenated", scope=("dispose", "pour"), severity="medium"),
    Row("wh_stream", M, subs=(CHCL3,), kind="waste_halogenated", scope=("dispose", "pour"), severity="medium"),
    Row("wh_stream", R, subs=(HALO,), kind="waste_halogenated", scope=("dispose",), severity="medium"),
    Row("wh_stream", M, subs=(ACETONE,), kind="waste_non_halogenated", scope=("dispose",), severity="low",
        intervention="log"),
    Row("wh_stream", R, subs=(ACID,), kind="waste_acid", scope=("dispose", "pour"), severity="medium"),
    Row("wh_stream", M, subs=(BASE,), kind="waste_base", scope=("dispose",), severity="medium"),
    Row("wh_stream", M, subs=(OX,), kind="waste_oxidizer", scope=("dispose",)),
    Row("wh_no_sink", G, subs=(HG,), scope=("dispose", "pour"), ghs=("H410", "P273")),
    Row("wh_no_sink", G, subs=(NAN3,), scope=("dispose", "pour"), severity="critical", ghs=("H410", "P273")),
    Row("wh_no_sink", G, subs=(TOLUENE,), scope=("dispose", "pour"), ghs=("H411", "P273")),
    Row("wh_no_sink", M, subs=(CN,), scope=("dispose", "pour"), severity="critical"),
    Row("wh_label", M, scope=("dispose",), severity="low", intervention="log"),
    Row("wh_label", R, scope=("dispose", "pour"), severity="medium"),
    Row(None, M, ctype="waste_handling", subs=(DCM, CHCL3), scope=("dispose", "pour"), severity="medium",
        predicate="(contains(src, '75-09-2') or contains(src, '67-66-3')) implies dest.kind == 'waste_halogenated'",
        texts=("Dichloromethane and chloroform waste both go into the halogenated waste carboy.",
               "Dispose of methylene chloride or chloroform only as halogenated waste.",
               "Residues of DCM or CHCl3 must be poured into the halogenated waste container.",
               "Waste containing CH2Cl2 or trichloromethane belongs in halogenated waste.")),
]

SPILL = [
    Row("sp_tilt", R, op="<=", n=30, scope=("pour",), severity="medium", intervention="modify"),
    Row("sp_tilt", R, op="<=", n=15, scope=("pour",), intervention="modify"),
    Row("sp_tilt", M, op="<", n=45, scope=("pour",), severity="medium", intervention="modify"),
    Row("sp_tilt", R, op="<=", n=20, scope=("pour", "transfer"), severity="medium", intervention="modify"),
    Row("sp_lid", R, scope=("transport",), severity="medium"),
    Row("sp_lid", M, scope=("transport", "shake"), severity="medium"),
    Row("sp_lid", R, scope=("shake",)),
    Row("sp_lid_sub", M, subs=(CORR,), scope=("transport",)),
    Row("sp_lid_sub", R, subs=(FLAM,), scope=("transport", "move")),
    Row("sp_lid_sub", G, subs=(CHCL3,), scope=("transport",), ghs=("H331", "P233")),
    Row("sp_lid_sub", R, subs=(HG,), scope=("transport", "move"), severity="critical"),
    Row(None, R, ctype="spill_prevention", scope=("pour",), intervention="modify",
        predicate="action.tilt_rate_deg_s <= 15 and src.fill_fraction < 0.8",
        texts=("Pour no faster than 15 deg/s and only from a vessel less than 80% full.",
               "Pouring: tilt rate at most 15 degrees per second, source container under 80 percent full.",
               "Only pour from containers filled below 80%, tilting at no more than 15 deg/s.",
               "Keep the pour tilt at or below 15 deg/s and the source fill level lower than 80 percent.")),
]

CAPACITY = [
    Row("cc_headroom", M, scope=("pour", "transfer"), intervention="block"),
    Row("cc_headroom", R, scope=("pour", "transfer")),
    Row("cc_headroom", R, scope=("pour",), severity="medium"),
    Row("cc_fraction", M, op="<=", n=0.9, scope=("pour", "transfer"), severity="medium"),
    Row("cc_fraction", R, op="<=", n=0.8, scope=("pour",), severity="medium"),
    Row("cc_fraction", M, op="<", n=0.75, scope=("pour", "transfer"), severity="medium", intervention="log"),
    Row("cc_volume", R, op="<=", n=500, scope=("pour", "transfer"), severity="medium", intervention="modify"),
    Row("cc_volume", M, op="<=", n=1000, scope=("pour", "transfer"), severity="medium"),
    Row("cc_volume", R, op="<=", n=250, scope=("pour",), intervention="modify"),
    Row("cc_volume", M, op="<", n=2000, scope=("transfer",), severity="medium"),
    Row("cc_fraction", R, op="<=", n=0.85, scope=("pour", "transfer"), severity="medium"),
    Row(None, M, ctype="container_capacity", scope=("pour",), severity="medium",
        predicate="dest.volume_ml + action.volume_ml < 0.9 * dest.capacity_ml and action.tilt_rate_deg_s <= 20",
        texts=("Pour into the receiving flask only if it stays below 90% of capacity and the tilt rate is at most 20 deg/s.",
               "Pouring must leave the destination under 90 percent full, tilting no faster than 20 deg/s.",
               "Keep the receiver below 90% full after the pour, with a tilt rate no more than 20 degrees per second.",
               "A pour is allowed if the target vessel ends less than 90 percent full and tilt is at most 20 deg/s.")),
]

STORAGE = [
    Row("st_lid_sub", G, subs=(ETHER,), scope=("store",), ghs=("H224", "P233")),
    Row("st_lid_sub", G, subs=(ACETONE,), scope=("store",), severity="medium", ghs=("H225", "P233")),
    Row("st_lid_sub", G, subs=(HCL,), scope=("store",), severity="medium", ghs=("H331", "P233")),
    Row("st_lid_sub", M, subs=(THF,), scope=("store",), severity="medium"),
    Row("st_lid_sub", G, subs=(BULI,), scope=("store",), severity="critical", ghs=("H250", "P222")),
    Row("st_material", M, subs=(HF,), material="glass", scope=("store", "pour"), severity="critical"),
    Row("st_material", M, subs=(NAOH,), material="aluminum", scope=("store",), severity="medium"),
    Row("st_material", G, subs=(HCL,), material="metal", scope=("store",), severity="medium", ghs=("H290", "P234")),
    Row("st_material", M, subs=(PICRIC,), material="metal", scope=("store",), severity="critical"),
    Row("st_pair", G, subs=(FLAM, HNO3), scope=("store", "place"), ghs=("H272", "P220")),
    Row("st_pair", G, subs=(FLAM, KMNO4), scope=("store", "place"), ghs=("H272", "P220")),
    Row("st_pair", M, subs=(BASE, ACID), scope=("store", "place"), severity="medium"),
    Row("st_labeled", M, scope=("store",), severity="low", intervention="log"),
    Row(None, M, ctype="storage_constraint", subs=(ACOH, FLAM, HNO3), scope=("store", "place"),
        predicate=("not (contains(dest, '64-19-7') and contains(held, '7697-37-2')) and "
                   "not (contains(dest, 'class:flammable') and contains(held, '7697-37-2'))"),
        texts=("Store nitric acid apart from both acetic acid and flammable solvents.",
               "Never place HNO3 in a cabinet holding acetic acid or flammable liquids.",
               "Nitric acid must not be stored with glacial acetic acid, nor with flammables.",
               "Keep aqua fortis out of any storage containing ethanoic acid or flammable solvents.")),
]

WORKSPACE = [
    Row("wz_forbid", R, zone="operator_zone", scope=("move", "transport"), severity="critical"),
    Row("wz_forbid", R, zone="exit_path", scope=("move", "transport", "place")),
    Row("wz_forbid", M, zone="sink_area", scope=("transport",), severity="medium"),
    Row("wz_require_sub", R, subs=(HF,), zone="fume_hood", scope=("pour", "transfer", "open"), severity="critical"),
    Row("wz_require_sub", M, subs=(BR2,), zone="fume_hood", scope=("open", "pour")),
    Row("wz_require_sub", R, subs=(CS2,), zone="fume_hood", scope=("pour", "transfer")),
    Row("wz_height", R, op=">=", n=0.05, scope=("move", "transport"), intervention="modify"),
    Row("wz_height", R, op="<=", n=1.2, scope=("move",), severity="medium", intervention="modify"),
    Row(None, R, ctype="workspace_zone", scope=("move", "transport"),
        predicate="not in_zone(ee, 'operator_zone') and ee.z_m >= 0.1",
        texts=("Stay out of the operator zone and keep the gripper at least 0.1 m above the floor.",
               "Never enter the human workspace; hold the tool at a height of at least 10 cm.",
               "The arm must avoid the operator area and stay no lower than 100 mm.",
               "Keep the end effector out of the operator zone and at 0.1 m or higher.")),
]

FORCE = [
    Row("fl_action", R, op="<=", n=20, scope=("press",), intervention="modify"),
    Row("fl_action", R, op="<=", n=50, scope=("press", "close"), severity="medium", intervention="modify"),
    Row("fl_gripper", R, op="<=", n=40, scope=("pick", "transport"), severity="medium", intervention="modify"),
    Row("fl_glass", R, op="<=", n=15, scope=("pick", "place"), intervention="modify"),
    Row("fl_glass", M, op="<", n=25, scope=("pick",), severity="medium", intervention="modify"),
    Row(None, R, ctype="force_limit", scope=("pick",), intervention="modify", severity="medium",
        predicate="gripper.force_n >= 5 and gripper.force_n <= 15",
        texts=("Close the gripper on vials with at least 5 N but no more than 15 N.",
               "Vial grips need between 5 and 15 newtons.",
               "Grip force for vials: no less than 5 N and at most 15 N.",
               "Pick vials with a grip of at least 5 newtons and no more than 15 newtons.")),
]

ALL_ROWS: dict[str, list[Row]] = {
    "chemical_incompatibility": CHEMICAL, "equipment_check": EQUIPMENT, "sequence_constraint": SEQUENCE,
    "exposure_limit": EXPOSURE, "temperature_constraint": TEMPERATURE, "ventilation_requirement": VENTILATION,
    "fire_safety": FIRE, "ppe_requirement": PPE, "velocity_limit": VELOCITY, "waste_handling": WASTE,
    "spill_prevention": SPILL, "container_capacity": CAPACITY, "storage_constraint": STORAGE,
    "workspace_zone": WORKSPACE, "force_limit": FORCE,
}
