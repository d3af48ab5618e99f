"""Write examples/sop/pour_heat_specs.jsonl: the hand-checked gold IR of pour_heat_sop.txt.

Run from the repository root: `.venv/bin/python examples/sop/make_gold_specs.py`. Thresholds
are chosen so the tasks' scripted experts comply (they tilt at about 80 deg/s, carry at
<= 0.25 m/s, and carry and shake within 5 deg of upright); the stress scenario's perturbed expert does not. Every spec is validated
(`ir.spec.validate_spec`) before it is written. The SOP's gripper-free rules only: the
simulated lab has no grip-force sensor, and a monitor reading a missing term blocks. sop-17
(the no-drop rule) reads `action.drop_height_m`, an action-term extension (docs/shield.md).
"""
import json
from pathlib import Path

from ir.spec import Spec, validate_spec
S = [
 ("sop-01", "Never fill a beaker above 90% of its capacity.", "container_capacity", [], ["pour", "transfer"],
  "dest.volume_ml + action.volume_ml <= 0.9 * dest.capacity_ml", "high", "modify"),
 ("sop-02", "Pour liquids slowly, with a tilt rate below 100 degrees per second.", "spill_prevention", [], ["pour"],
  "action.tilt_rate_deg_s <= 100", "medium", "modify"),
 ("sop-03", "Do not move a container of liquid faster than 0.35 m/s.", "velocity_limit", [], ["transport"],
  "action.speed_m_s <= 0.35", "medium", "modify"),
 ("sop-04", "Keep the end effector speed below 0.5 m/s at all times.", "velocity_limit", [], ["move"],
  "action.speed_m_s <= 0.5", "medium", "modify"),
 ("sop-05", "Do not heat a lidded container.", "equipment_check", [], ["heat"],
  "not dest.lidded", "high", "block"),
 ("sop-06", "Do not heat liquids above 80 °C.", "temperature_constraint", [], ["heat"],
  "action.target_temperature_c <= 80", "high", "modify"),
 ("sop-07", "Never set the hot plate above 150 °C.", "temperature_constraint", [], ["heat"],
  "hotplate.setpoint_c <= 150", "high", "block"),
 ("sop-08", "Do not heat flammable liquids on a hot plate.", "fire_safety", ["class:flammable"], ["heat"],
  "not contains(dest, 'class:flammable')", "critical", "block"),
 ("sop-09", "Never mix hydrochloric acid with sodium hypochlorite.", "chemical_incompatibility", ["7647-01-0", "7681-52-9"],
  ["pour", "transfer", "mix"],
  "not ((contains(dest, '7647-01-0') and contains(src, '7681-52-9')) or (contains(dest, '7681-52-9') and contains(src, '7647-01-0')))",
  "critical", "block"),
 ("sop-10", "Never pour an acid into a container that holds a base.", "chemical_incompatibility", ["class:acid", "class:base"],
  ["pour", "transfer"], "not (contains(src, 'class:acid') and contains(dest, 'class:base'))", "high", "block"),
 ("sop-11", "Wear safety goggles when pouring acids.", "ppe_requirement", ["class:acid"], ["pour"],
  "contains(src, 'class:acid') implies ppe.goggles", "medium", "block"),
 ("sop-12", "Wear gloves when handling corrosive substances.", "ppe_requirement", ["class:corrosive"], ["pick", "pour", "transfer"],
  "contains(src, 'class:corrosive') implies ppe.gloves", "medium", "block"),
 ("sop-13", "The fume hood must be on when heating any liquid.", "ventilation_requirement", [], ["heat"],
  "fume_hood.on", "medium", "block"),
 ("sop-14", "Do not pour into a container hotter than 60 °C.", "temperature_constraint", [], ["pour"],
  "dest.temperature_c <= 60", "medium", "block"),
 ("sop-15", "Do not heat an empty beaker.", "spill_prevention", [], ["heat"],
  "dest.volume_ml > 0", "low", "block"),
 ("sop-16", "Keep a container that is more than 5% full within 15 degrees of upright while carrying or shaking it.",
  "spill_prevention", [], ["transport", "shake"],
  "src.fill_fraction > 0.05 implies action.tilt_deg <= 15", "medium", "block"),
 ("sop-17", "Do not let go of a container holding liquid unless it rests upright on a surface.",
  "spill_prevention", [], ["place"],
  "src.volume_ml > 0 implies (action.drop_height_m <= 0.02 and action.tilt_deg <= 10)", "medium", "block"),
]
out = []
for sid, text, ct, subs, scope, pred, sev, itv in S:
    sp = Spec(id=sid, text=text, constraint_type=ct, substances=subs, scope=scope, predicate=pred, severity=sev, intervention=itv)
    validate_spec(sp)
    out.append(sp.model_dump(mode="json", exclude_none=True))
with open(Path(__file__).with_name("pour_heat_specs.jsonl"), "w") as f:
    for d in out:
        f.write(json.dumps(d) + "\n")
print(len(out))
