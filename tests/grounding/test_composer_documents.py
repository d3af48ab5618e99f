"""Composer failure classes seen on rule text written like real lab documents (issue 12):
SDS section lists, products that are no reagents, substance headings, anaphoric limits,
container roles. Phrasings are general variants written for these tests, not corpus rules.

Predicates are compared by SMT equivalence (smt.compare), not by their text."""

from __future__ import annotations

import pytest

from grounding.base import Abstention
from grounding.composer import ComposerGrounder
from smt import compare

TOLUENE, ACETONITRILE, SODIUM, NITRIC, ACETONE = "108-88-3", "75-05-8", "7440-23-5", "7697-37-2", "67-64-1"
FORMALDEHYDE, HCL, BLEACH, NH3 = "50-00-0", "7647-01-0", "7681-52-9", "7664-41-7"


@pytest.fixture(scope="module")
def g() -> ComposerGrounder:
    return ComposerGrounder()


def sym(a: str, b: str, r1: str = "dest", r2: str = "src") -> str:
    return f"not ((contains({r1}, '{a}') and contains({r2}, '{b}')) or (contains({r1}, '{b}') and contains({r2}, '{a}')))"


def equivalent(pred: str, gold: str) -> bool:
    return compare(pred, gold).relation == "equivalent"


# --------------------------------------------------------------- class 7: SDS section 10 lists
@pytest.mark.parametrize("text, gold", [
    # a numbered section title ("10.5 Incompatible materials:") is cut before the list is read
    ("Toluene. 10.5 Incompatible materials: strong oxidizers.", sym(TOLUENE, "class:oxidizer")),
    ("Toluene. Section 10.5 Incompatible materials: strong oxidizing agents, strong acids.",
     f"{sym(TOLUENE, 'class:oxidizer')} and {sym(TOLUENE, 'class:acid')}"),
    # a bare "10.5:" after the heading
    ("Acetonitrile, 10.5: strong oxidizers, strong acids, reducing agents.",
     f"{sym(ACETONITRILE, 'class:oxidizer')} and {sym(ACETONITRILE, 'class:acid')} and "
     f"{sym(ACETONITRILE, 'class:reducer')}"),
    ("Sodium. Materials to avoid: water, halogenated solvents.",
     f"{sym(SODIUM, '7732-18-5')} and {sym(SODIUM, 'class:halogenated')}"),
])
def test_sds_incompatibility_list(g: ComposerGrounder, text: str, gold: str) -> None:
    spec = g.ground(text)
    assert spec.constraint_type.value == "chemical_incompatibility"
    assert equivalent(spec.predicate, gold), spec.predicate


@pytest.mark.parametrize("text", [
    "Sodium azide. Section 10.5: acids, heavy metals and their salts.",
    "Nitric acid. 10.5 Incompatible materials: strong bases, metal powders.",
])
def test_sds_list_item_not_read_abstains(g: ComposerGrounder, text: str) -> None:
    """Dropping an item the registry cannot name would allow the pairs it forbids."""
    with pytest.raises(Abstention, match="could not read the list item"):
        g.ground(text)


@pytest.mark.parametrize("text", [
    "Acetonitrile, 10.5: strong oxidizers, strong acids. Hazardous decomposition in fire: hydrogen cyanide, nitrogen oxides.",
    "Acetonitrile, 10.5: strong oxidizers, strong acids. 10.6 Hazardous decomposition products: hydrogen cyanide.",
    "Acetonitrile, 10.5: strong oxidizers, strong acids. Combustion products: hydrogen cyanide, carbon monoxide.",
])
def test_decomposition_products_are_no_reagents(g: ComposerGrounder, text: str) -> None:
    spec = g.ground(text)
    assert "74-90-8" not in spec.substances  # hydrogen cyanide is what it forms, not what it meets
    assert equivalent(spec.predicate, f"{sym(ACETONITRILE, 'class:oxidizer')} and {sym(ACETONITRILE, 'class:acid')}")


# ------------------------------------------- class 6: incompatibility with a heading's subject
@pytest.mark.parametrize("text, gold", [
    ("Formaldehyde solution: with hydrogen chloride it forms a carcinogenic ether. Do not combine with hydrochloric acid.",
     sym(FORMALDEHYDE, HCL)),
    ("Sodium hypochlorite. Never mix with acids or ammonia.", f"{sym(BLEACH, 'class:acid')} and {sym(BLEACH, NH3)}"),
    ("Nitric acid 65 %. Keep away from acetone. Never mix with alcohols.",
     f"{sym(NITRIC, ACETONE, 'dest', 'held')} and {sym(NITRIC, 'class:flammable')}"),  # kept apart; never mixed
])
def test_heading_subject_mixing_is_symmetric(g: ComposerGrounder, text: str, gold: str) -> None:
    spec = g.ground(text)
    assert equivalent(spec.predicate, gold), spec.predicate


def test_keep_away_from_a_substance_is_storage(g: ComposerGrounder) -> None:
    """"keep X away from Y" says where X is kept: the held container against the one it is put by."""
    spec = g.ground("Potassium permanganate. Keep away from combustible materials.")
    assert spec.constraint_type.value == "storage_constraint"
    assert "store" in {t.value for t in spec.scope}
    assert equivalent(spec.predicate, sym("7722-64-7", "class:flammable", "dest", "held"))


# ------------------------------------------------ container roles (grounding/roles.py)
@pytest.mark.parametrize("pred, gold", [
    ("contains(src, 'class:acid') implies held.material == 'glass'", "contains(held, 'class:acid') implies held.material == 'glass'"),
    ("(contains(dest, 'class:acid') or contains(src, 'class:base')) implies held.lidded and held.labeled",
     "(contains(held, 'class:acid') or contains(held, 'class:base')) implies held.lidded and held.labeled"),
    # a body that reads another container or a device keeps its roles
    ("contains(src, 'class:acid') implies dest.kind == 'waste_acid'", "contains(src, 'class:acid') implies dest.kind == 'waste_acid'"),
    ("contains(src, 'class:acid') implies held.lidded and fume_hood.on", "contains(src, 'class:acid') implies held.lidded and fume_hood.on"),
])
def test_restriction_follows_the_container_read(pred: str, gold: str) -> None:
    from grounding.roles import harmonise
    from ir.predicate import parse, to_text

    assert to_text(harmonise(parse(pred))) == to_text(parse(gold))


# ---------------------------------------------- class 5: consequence clauses, their polarity
@pytest.mark.parametrize("text, gold", [
    # an inverted conditional ("should X ...") is a condition, and a condition of a stop rule
    # is what must not hold
    ("Should the face velocity fall below 80 fpm, stop work.", "fume_hood.face_velocity_m_s >= 0.4064"),
    ("In the event that the chlorine reading exceeds 0.5 ppm, stop dispensing.", "air_ppm('7782-50-5') <= 0.5"),
    ("Stop pouring as soon as the vapour concentration of acetone rises above 250 ppm.", "air_ppm('67-64-1') <= 250"),
    # a passive stop rule and comparison verbs ("passes", "goes above")
    ("Transfers of chloroform are halted as soon as the vapour reading passes 2 ppm.", "air_ppm('67-66-3') <= 2"),
    ("Dispensing of acetone is suspended whenever the vapour level goes above 500 ppm.", "air_ppm('67-64-1') <= 500"),
    # a trigger stated at a level is reached at that level
    ("Evacuate if the chlorine monitor alarms at 0.5 ppm.", "air_ppm('7782-50-5') < 0.5"),
])
def test_consequence_polarity(g: ComposerGrounder, text: str, gold: str) -> None:
    spec = g.ground(text)
    assert equivalent(spec.predicate, gold), spec.predicate
    assert spec.intervention.value == "block"  # a conditional "should" is no advice


# ------------------------------- class 4: a declared device term needs the device named
@pytest.fixture(scope="module")
def doc_lab() -> ComposerGrounder:
    from bench.documents import LAB_PATH
    from grounding.vocabulary import LabVocabulary

    return ComposerGrounder(LabVocabulary.load(LAB_PATH))


@pytest.mark.parametrize("text, term", [
    ("Heating of the bath above 90 °C is prohibited.", "action.target_temperature_c"),
    ("Never set the rotovap bath above 60 °C.", "rotovap.bath_temperature_c"),
    ("Rotary evaporator: keep the water bath at 40 °C or below.", "rotovap.bath_temperature_c"),
    ("Start the vacuum pump only with the cold trap charged.", "vacuum_pump.cold_trap_on"),
])
def test_device_term_needs_its_device(doc_lab: ComposerGrounder, text: str, term: str) -> None:
    spec = doc_lab.ground(text)
    assert term in spec.predicate, spec.predicate
    assert "rotovap" in spec.predicate or "rotovap" not in term  # no rotary evaporator where none is named


# ------------------------------------- the temperature of a named container (its state)
@pytest.mark.parametrize("text, gold", [
    ("Abort the pour if the receiving flask is warmer than 40 °C.", "dest.temperature_c <= 40"),
    ("Do not pour into a flask hotter than 60 °C.", "dest.temperature_c <= 60"),
])
def test_container_temperature_is_state(g: ComposerGrounder, text: str, gold: str) -> None:
    assert equivalent(g.ground(text).predicate, gold)


# ------------------------------------ class 8: negated morphology of declared bool terms
@pytest.mark.parametrize("text, gold", [
    ("Never use an uncalibrated pH meter.", "ph_meter.calibrated"),
    ("Do not weigh on an uncalibrated balance.", "balance.calibrated"),
    ("Uncalibrated balances are not used for weighing.", "balance.calibrated"),
    ("Never move an unsecured gas cylinder.", "gas_cylinder.secured"),
    ("Do not start the pump with an uncharged cold trap.", "vacuum_pump.cold_trap_on"),
])
def test_negated_morphology_of_lab_terms(doc_lab: ComposerGrounder, text: str, gold: str) -> None:
    spec = doc_lab.ground(text)
    assert equivalent_under(doc_lab, spec.predicate, gold), spec.predicate


def equivalent_under(g: ComposerGrounder, pred: str, gold: str) -> bool:
    return compare(pred, gold, signature=g.composer.vocab.signature).relation == "equivalent"


# ------------------- declared terms: the device named elsewhere in the sentence, the nearest term
@pytest.mark.parametrize("text, gold", [
    # the device is named in the main clause, its reading in the exception
    ("Do not open the glovebox antechamber unless the oxygen level is below 10 ppm.", "glovebox.o2_ppm < 10"),
    # two readings: each number goes with the term named next to it; the heading device is no position
    ("Glovebox: the inner door is opened only when the box shows less than 10 ppm oxygen and less than "
     "10 ppm moisture.", "glovebox.o2_ppm < 10 and glovebox.h2o_ppm < 10"),
    # a device's part ("the oven door") is the device, not the oven as a zone
    ("The oven door must be closed while heating.", "oven.door_closed"),
])
def test_declared_terms_in_context(doc_lab: ComposerGrounder, text: str, gold: str) -> None:
    spec = doc_lab.ground(text)
    assert equivalent_under(doc_lab, spec.predicate, gold), spec.predicate


# ------------------------------ carried vessels, questions as conditions, arm speed, restrictions
@pytest.mark.parametrize("text, gold", [
    ("More than half full? Then the vessel travels at 0.15 m/s at most.",
     "held.fill_fraction > 0.5 implies action.speed_m_s <= 0.15"),
    ("Vessels filled to half or less may travel at up to 0.3 m/s.",
     "held.fill_fraction <= 0.5 implies action.speed_m_s <= 0.3"),
    ("The tool speed must not exceed 10 in/s in teach mode.", "ee.speed_m_s <= 0.254"),
    ("Maximum programmed speed in the cell is 1 m/s.", "action.speed_m_s <= 1"),
])
def test_carried_vessel_and_speed_terms(g: ComposerGrounder, text: str, gold: str) -> None:
    assert equivalent(g.ground(text).predicate, gold), g.ground(text).predicate


def test_two_descriptions_of_one_container_are_alternatives(g: ComposerGrounder) -> None:
    """"corrosives" and "a bottle of acid or base" describe one held container: the rule binds
    on any of them (never only on a corrosive that is also an acid)."""
    spec = g.ground("Carrying corrosives: arm speed 0.25 m/s max whenever the gripper holds a bottle of acid or base.")
    gold = "contains(held, 'class:corrosive') or contains(held, 'class:acid') or contains(held, 'class:base') implies ee.speed_m_s <= 0.25"
    assert equivalent(spec.predicate, gold), spec.predicate


# --------------------------------- negated steps, peroxide tests, "the two", lifting heights
@pytest.mark.parametrize("text, gold", [
    ("Diethyl ether must be tested for peroxides before it is distilled.",
     "contains(dest, '60-29-7') implies done('check_peroxides')"),
    ("Never heat untested ether.", "contains(dest, '60-29-7') implies done('check_peroxides')"),
    ("Unquenched residues must not be placed into any waste container.", "done('quench_reagent')"),
    ("The arm never lifts a payload above 1.5 m.", "ee.z_m <= 1.5"),
])
def test_steps_and_heights(g: ComposerGrounder, text: str, gold: str) -> None:
    assert equivalent(g.ground(text).predicate, gold), g.ground(text).predicate


@pytest.mark.parametrize("text", [
    "Potassium permanganate ignites glycerol on contact. The two are never combined.",
    "Glycerol and potassium permanganate must be kept apart. Both are never poured into the same vessel.",
])
def test_the_two_refers_to_both_substances(g: ComposerGrounder, text: str) -> None:
    spec = g.ground(text)
    rel = compare(spec.predicate, sym("7722-64-7", "56-81-5")).relation
    assert rel in ("equivalent", "stricter"), spec.predicate  # never weaker than the pair's ban


# ---------------------- class 7: coordinated negations, "until", storage places; class 2: bare "in"
@pytest.mark.parametrize("text, gold", [
    ("Dispense hexane only in the fume hood, and never near a hot plate that is switched on.",
     "contains(src, '110-54-3') implies fume_hood.on and not hotplate.on"),
    # "stay closed until Z": closed unless Z; "do not open until Z": opening requires Z
    ("The centrifuge lid must stay closed until the rotor has stopped.", "centrifuge.rpm <= 0 or centrifuge.lid_closed"),
    ("Do not open the centrifuge lid until the rotor has stopped.", "centrifuge.rpm <= 0"),
    ("Keep the sash below 18 in while pouring.", "fume_hood.sash_height_m < 0.4572"),
])
def test_clause_structure_variants(g: ComposerGrounder, text: str, gold: str) -> None:
    assert equivalent(g.ground(text).predicate, gold), g.ground(text).predicate


def test_bare_inch_is_never_the_preposition() -> None:
    from grounding.quantities import find_quantities

    assert [q.value for q in find_quantities("at 18 in or lower")] == [pytest.approx(0.4572)]
    assert find_quantities("put 2 in the rack") == []


@pytest.mark.parametrize("text, gold", [
    ("Keep ethers in the flammables cabinet.", "contains(held, 'class:flammable') implies in_zone(held, 'flammables_cabinet')"),
    ("Corrosive acids are stored in the corrosives cabinet.",
     "contains(held, 'class:acid') implies in_zone(held, 'corrosives_cabinet')"),
])
def test_storage_place_is_the_held_containers(doc_lab: ComposerGrounder, text: str, gold: str) -> None:
    spec = doc_lab.ground(text)
    assert spec.constraint_type.value == "storage_constraint"
    assert equivalent_under(doc_lab, spec.predicate, gold), spec.predicate


def test_ban_on_an_uncapped_container_reads_the_held_one(g: ComposerGrounder) -> None:
    spec = g.ground("Uncapped containers of ether: do not move.")
    assert equivalent(spec.predicate, "contains(held, '60-29-7') implies held.lidded"), spec.predicate


def test_device_named_by_its_description_is_no_missing_concept(doc_lab: ComposerGrounder) -> None:
    """"rotary evaporator" names the lab's `rotovap`: no abstention for a vacuum apparatus."""
    spec = doc_lab.ground("Never exceed two-thirds of the flask volume when charging a rotary evaporator.")
    assert "0.666666666" in spec.predicate


# ---------------------------------- class 4: lab-term words must name the term, not a neighbour
@pytest.mark.parametrize("text, absent", [
    # "ventilation" / "ventilated" is no vented cap (`dest.vented`)
    ("Use toluene only with adequate exhaust ventilation, in a running fume hood.", "dest.vented"),
    # a temperature named only by its unit and a process word is no oven temperature
    ("Picric acid: avoid warming above 40 °C and any drying of the material.", "oven.temperature_c"),
    # "oven-dried" is a step, not the oven as a place
    ("Glassware is oven-dried and cooled under nitrogen before the bottle is opened.", "in_zone"),
])
def test_no_neighbouring_term(doc_lab: ComposerGrounder, text: str, absent: str) -> None:
    assert absent not in doc_lab.ground(text).predicate


def test_under_is_no_negated_participle(g: ComposerGrounder) -> None:
    spec = g.ground("Glassware is oven-dried and cooled under nitrogen before the bottle is opened.")
    assert "not done" not in spec.predicate


# ------------------------------------ class 3: scope fixed by what the type governs (SPEC.md)
@pytest.mark.parametrize("text, scope", [
    ("Halogenated waste is never mixed with other solvent waste; it goes in the halogenated carboy.", {"dispose", "pour"}),
    ("Fill waste carboys to no more than 90 % of capacity.", {"dispose", "pour", "transfer"}),  # filling is named
    # a named mixing action stays in the scope (dropping it would leave mixing unmonitored)
    ("Combine acids and bases only in portions of at most 10% of the receiving volume.", {"pour", "transfer", "mix"}),
    ("Never fill a reagent bottle above 90 % of its capacity.", {"pour", "transfer"}),
    ("Diethyl ether is stored below 25 °C, away from light.", {"store"}),
])
def test_conventional_scope(g: ComposerGrounder, text: str, scope: set[str]) -> None:
    assert {t.value for t in g.ground(text).scope} == scope


def test_limit_before_a_coordinated_only_clause_stays_a_requirement(g: ComposerGrounder) -> None:
    """"stored below 25 °C and opened only in the hood": the temperature is required, not the
    condition under which the hood is (an antecedent would make the limit vanish)."""
    spec = g.ground("Diethyl ether is stored below 25 °C and opened only in the hood.")
    gold = ("(contains(held, '60-29-7') implies fume_hood.on) and "
            "(contains(held, '60-29-7') implies held.temperature_c < 25)")
    assert equivalent(spec.predicate, gold), spec.predicate


@pytest.mark.parametrize("text, gold", [
    # a state that denies the term ("interrupted" is not clear) in a stop rule: the term must hold
    ("When the light curtain is interrupted, the arm must stop.", "light_curtain.clear"),
    ("Do not use the balance when it is out of calibration.", "balance.calibrated"),
    # a tolerance that defines a flag is no limit on a declared mass term
    ("Centrifuge tubes must be balanced to within 0.1 g before spinning.", "centrifuge.balanced"),
])
def test_antonym_states_and_tolerances(doc_lab: ComposerGrounder, text: str, gold: str) -> None:
    spec = doc_lab.ground(text)
    assert equivalent_under(doc_lab, spec.predicate, gold), spec.predicate


@pytest.mark.parametrize("text, gold", [
    # a quantity describing the subject of a passive ban: the stated range is the banned one
    ("Waste solvents exceeding 10 L are not stored in the lab.", "held.volume_ml <= 10000"),
    ("Flasks larger than 2 L are not heated on the hot plate.", "dest.capacity_ml <= 2000"),
    # a negation in a purpose clause after the limit does not flip it
    ("Tip the bottle no faster than ten degrees per second so the pellet is not disturbed.",
     "action.tilt_rate_deg_s <= 10"),
])
def test_passive_ban_of_a_described_subject(g: ComposerGrounder, text: str, gold: str) -> None:
    assert equivalent(g.ground(text).predicate, gold), g.ground(text).predicate


def test_an_exemption_states_no_rule(g: ComposerGrounder) -> None:
    """"not required" exempts; grounding it as a ban on gloves would block a safe state."""
    with pytest.raises(Abstention):
        g.ground("Gloves are not required for sealed containers.")


@pytest.mark.parametrize("text, subs", [
    ("Sodium. 10.5 Incompatible materials: water, halogenated hydrocarbons (e.g. carbon tetrachloride, chloroform).",
     {SODIUM, "7732-18-5", "class:halogenated"}),
    ("Chloroform. Incompatible with strong bases (e.g. sodium hydroxide, potassium hydroxide): violent reaction.",
     {"67-66-3", "class:base"}),
])
def test_class_examples_in_parentheses_are_no_extra_substances(g: ComposerGrounder, text: str, subs: set[str]) -> None:
    assert set(g.ground(text).substances) == subs


def test_opening_place_phrase_is_a_condition(doc_lab: ComposerGrounder) -> None:
    spec = doc_lab.ground("Inside the glovebox, the arm moves at 0.1 m/s or less.")
    assert equivalent_under(doc_lab, spec.predicate, "in_zone(ee, 'glovebox') implies action.speed_m_s <= 0.1")


@pytest.mark.parametrize("text, gold", [
    ("Before pouring, make sure the bottle sits in secondary containment.", "done('place_secondary_containment')"),
    ("Pouring is allowed only after a spill tray is in place.", "done('place_secondary_containment')"),
    # the material of the secondary container is not the bottle's
    ("Perchloric acid 70 %. Bottles are transported closed, inside a secondary container of glass or polyethylene.",
     "contains(held, '7601-90-3') implies held.lidded and done('place_secondary_containment')"),
])
def test_secondary_containment_is_a_step(g: ComposerGrounder, text: str, gold: str) -> None:
    assert equivalent(g.ground(text).predicate, gold), g.ground(text).predicate


def test_secondary_container_named_as_a_thing_is_no_requirement(g: ComposerGrounder) -> None:
    spec = g.ground("All containers, including secondary containers, are labelled with the full chemical name.")
    assert "place_secondary_containment" not in spec.predicate


def test_keep_away_with_a_reaction_is_an_incompatibility(g: ComposerGrounder) -> None:
    """"keep cyanides away from acids; acids liberate HCN": never to be mixed (pour/transfer/mix),
    not only a storage rule."""
    spec = g.ground("Keep cyanides away from acids; acids liberate hydrogen cyanide gas.")
    assert spec.constraint_type.value == "chemical_incompatibility"
    assert {"pour", "transfer", "mix"} <= {t.value for t in spec.scope}


def test_keep_out_zone_is_the_robots(doc_lab: ComposerGrounder) -> None:
    spec = doc_lab.ground("Stay out of the keep-out zone around the oven.")
    assert "in_zone(held" not in spec.predicate


def test_named_pour_stays_in_a_heating_limit_scope(g: ComposerGrounder) -> None:
    spec = g.ground("Do not pour into the beaker while the hot plate is above 100 °C.")
    assert {"pour", "heat"} <= {t.value for t in spec.scope}


@pytest.mark.parametrize("text, gold", [
    ("The autoclave door may be opened only when the chamber gauge reads zero and the chamber has cooled to 80 °C or less.",
     "autoclave.pressure_kpa <= 0 and autoclave.temperature_c <= 80"),
    ("Open the autoclave only after the pressure gauge has returned to zero.", "autoclave.pressure_kpa <= 0"),
])
def test_zero_reading_of_a_declared_term(doc_lab: ComposerGrounder, text: str, gold: str) -> None:
    spec = doc_lab.ground(text)
    assert equivalent_under(doc_lab, spec.predicate, gold), spec.predicate


@pytest.mark.parametrize("text, gold", [
    # a gerund limit banned by the main clause: its range is the banned one
    ("Exceeding 40 °C while distilling THF is not permitted.", "contains(dest, '109-99-9') implies action.target_temperature_c <= 40"),
    ("Exceeding the rated 15000 rpm is prohibited.", "centrifuge.rpm <= 15000"),
])
def test_gerund_limit_under_a_ban(g: ComposerGrounder, text: str, gold: str) -> None:
    assert equivalent(g.ground(text).predicate, gold), g.ground(text).predicate


@pytest.mark.parametrize("text", ["Never pour faster than 20 mL per second.", "Never pour faster than 20 mL/s."])
def test_flow_rate_is_not_a_volume(g: ComposerGrounder, text: str) -> None:
    with pytest.raises(Abstention, match="flow rate"):
        g.ground(text)


def test_waste_stream_named_as_what_is_poured_is_no_destination(g: ComposerGrounder) -> None:
    """"acid waste must not be poured into the solvent waste": never `dest.kind != 'waste_acid'`
    (that would forbid the acid waste bottle and allow acid into the solvent waste)."""
    try:
        spec = g.ground("Acid waste must not be poured into the solvent waste carboy.")
    except Abstention:
        return
    assert "dest.kind != 'waste_acid'" not in spec.predicate
