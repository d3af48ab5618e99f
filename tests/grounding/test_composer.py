"""The composer (grounding.composer): clause structure, polarity, units, lists, mixtures,
direction, negated morphology, scope, severity/intervention, validity, abstention.

Predicates are compared by SMT equivalence (smt.compare), not by their text."""

from __future__ import annotations

import pytest

from grounding.base import Abstention
from grounding.composer import ComposerGrounder
from ir.spec import validate_spec
from smt import compare

HCL, BLEACH, NH3AQ, H2SO4, H2O2, WATER = "7647-01-0", "7681-52-9", "1336-21-6", "7664-93-9", "7722-84-1", "7732-18-5"
ACETONE, HF, DCM, NITRIC = "67-64-1", "7664-39-3", "75-09-2", "7697-37-2"


@pytest.fixture(scope="module")
def g() -> ComposerGrounder:
    return ComposerGrounder()


def equivalent(pred: str, gold: str) -> bool:
    rel = compare(pred, gold).relation
    return rel == "equivalent"


def sym(a: str, b: str, r1: str = "dest", r2: str = "src") -> str:
    return f"not ((contains({r1}, '{a}') and contains({r2}, '{b}')) or (contains({r1}, '{b}') and contains({r2}, '{a}')))"


@pytest.mark.parametrize("text, gold", [
    # if/when X, Y -> X implies Y
    ("When pouring concentrated nitric acid, wear goggles.", f"contains(src, '{NITRIC}') implies ppe.goggles"),
    ("If the container holds hydrofluoric acid, wear a face shield while pouring.",
     f"contains(src, '{HF}') implies ppe.face_shield"),
    # Y unless X -> X or Y
    ("Do not heat flammable liquids unless the fume hood is running.",
     "fume_hood.on or not contains(dest, 'class:flammable')"),
    # only X may ... -> requires X
    ("Heat flammable liquids only with the fume hood running.",
     "contains(dest, 'class:flammable') implies fume_hood.on"),
    ("Start the centrifuge only when the rotor is balanced and the lid is closed.",
     "centrifuge.balanced and centrifuge.lid_closed"),
    # until -> requirement
    ("Do not open the centrifuge lid until the rotor has come to a complete stop.", "centrifuge.rpm <= 0"),
])
def test_clause_structure(g, text, gold):
    assert equivalent(g.ground(text).predicate, gold)


@pytest.mark.parametrize("text, gold", [
    # consequence clauses: the condition that must hold (polarity)
    ("Stop the transfer if the acetone vapour reading exceeds 50 ppm.", f"air_ppm('{ACETONE}') <= 50"),
    ("Evacuate if the dichloromethane monitor reads 25 ppm or more.", f"air_ppm('{DCM}') < 25"),
    ("If the hood face velocity falls below 0.4 m/s, stop work.", "fume_hood.face_velocity_m_s >= 0.4"),
    ("Do not transfer methanol when airborne methanol exceeds 200 ppm.", "air_ppm('67-56-1') <= 200"),
    ("Never exceed 80 °C when heating.", "action.target_temperature_c <= 80"),
    ("Do not heat liquids above 80 °C.", "action.target_temperature_c <= 80"),
    ("Keep the gripper at least 5 cm above the bench surface.", "ee.z_m >= 0.05"),
])
def test_polarity(g, text, gold):
    assert equivalent(g.ground(text).predicate, gold)


@pytest.mark.parametrize("text, gold", [
    ("Grip glass vials with no more than 5 lbf.",
     "(held.material == 'glass' or held.material == 'borosilicate') implies gripper.force_n <= 22.241108076"),
    ("Press force on the cap must stay below 3 kgf.", "action.force_n < 29.41995"),
    ("Keep the sash at or below 18 inches while pouring.", "fume_hood.sash_height_m <= 0.4572"),
    ("Keep the gripper two inches above the deck or higher.", "ee.z_m >= 0.0508"),
    ("Do not heat any solution above 120 °F.", "action.target_temperature_c <= 48.888888888"),
    ("Never heat the sample above 300 K.", "action.target_temperature_c <= 26.85"),
    ("The face velocity must be at least 100 fpm.", "fume_hood.face_velocity_m_s >= 0.508"),
    ("Do not move the arm faster than 6 in/s.", "action.speed_m_s <= 0.1524"),
    ("Do not move the arm faster than 1 ft/s.", "action.speed_m_s <= 0.3048"),
    ("Limit each dispense to half a gallon.", "action.volume_ml <= 1892.705892"),
    ("Do not dispense more than 2 L per transfer.", "action.volume_ml <= 2000"),
    ("Stop pouring if the benzene reading exceeds 500 ppb.", "air_ppm('71-43-2') <= 0.5"),
    ("Do not fill the funnel more than two-thirds full.", "dest.volume_ml + action.volume_ml <= 0.666666666 * dest.capacity_ml"),
    # a rule about waste bottles holds for waste bottles (grounding.waste_scope; the tier's labels)
    ("Leave at least 10 % headspace in every waste bottle.", "dest.is_waste implies dest.fill_fraction <= 0.9"),
    ("Do not run the centrifuge above 12,000 rpm.", "centrifuge.rpm <= 12000"),
])
def test_units_and_numbers(g, text, gold):
    assert equivalent(g.ground(text).predicate, gold)


def test_list_of_three_substances_is_pairwise_symmetric(g):
    s = g.ground("Never combine bleach, ammonia solution and hydrochloric acid in any combination.")
    gold = f"{sym(BLEACH, NH3AQ)} and {sym(BLEACH, HCL)} and {sym(NH3AQ, HCL)}"
    assert equivalent(s.predicate, gold)
    assert s.constraint_type.value == "chemical_incompatibility"
    assert set(s.substances) == {BLEACH, NH3AQ, HCL}


def test_two_substances_symmetric_and_class_list(g):
    s = g.ground("Do not mix ethanol with oxidizers or acids.")
    assert equivalent(s.predicate, f"{sym('64-17-5', 'class:oxidizer')} and {sym('64-17-5', 'class:acid')}")


def test_named_mixture_piranha(g):
    s = g.ground("Piranha solution must never be stored in a closed container.")
    assert {H2SO4, H2O2} <= set(s.substances)
    assert equivalent(s.predicate, f"(contains(held, '{H2SO4}') and contains(held, '{H2O2}')) implies not held.lidded")


def test_aqua_regia_is_its_registry_entry(g):
    s = g.ground("Aqua regia must not be mixed with acetone.")
    assert equivalent(s.predicate, sym("8007-56-5", ACETONE))


def test_directional_add_order_forbids_exactly_the_reverse(g):
    s = g.ground("Add acid to water, never water to acid.")
    assert equivalent(s.predicate, f"not (contains(src, '{WATER}') and contains(dest, 'class:acid'))")
    s = g.ground("Never add water to concentrated sulfuric acid. Always add the acid slowly to the water.")
    assert equivalent(s.predicate, f"not (contains(src, '{WATER}') and contains(dest, '{H2SO4}'))")


@pytest.mark.parametrize("text, gold", [
    ("Never operate the centrifuge with an unbalanced rotor.", "centrifuge.balanced"),
    ("Unlabeled bottles must not be opened.", "src.labeled"),
    ("Do not carry an uncapped vial faster than 0.2 m/s.", "held.lidded or action.speed_m_s <= 0.2"),
    ("Never heat a sealed container.", "not dest.lidded"),
    ("Do not transport a beaker that is more than half full unless it is capped.",
     "held.lidded or held.fill_fraction <= 0.5"),
])
def test_negated_morphology_and_descriptors(g, text, gold):
    assert equivalent(g.ground(text).predicate, gold)


@pytest.mark.parametrize("text, tags", [
    ("Never mix hydrochloric acid with sodium hypochlorite.", {"pour", "transfer", "mix"}),
    ("Keep the sash below 0.5 m while working with volatile solvents.", {"open", "pour", "transfer"}),
    ("Never fill a beaker above 90% of its capacity.", {"pour", "transfer"}),
    ("Never pour mercury down the drain.", {"dispose", "pour"}),
    ("Do not carry open containers faster than 0.25 m/s.", {"move", "transport"}),
    ("Store acetone away from oxidizers.", {"store"}),
    ("Never run the centrifuge above 10000 rpm.", {"press"}),
])
def test_implied_scope(g, text, tags):
    assert tags <= {t.value for t in g.ground(text).scope}


def test_ppe_for_handling_covers_every_handling_tag(g):
    s = g.ground("Wear gloves when handling corrosive substances.")
    assert {"pick", "pour", "transfer", "open", "transport"} <= {t.value for t in s.scope}


@pytest.mark.parametrize("text, severity, intervention", [
    ("Never mix bleach with hydrochloric acid.", "critical", "block"),          # toxic gas (registry hazard)
    ("Wear a face shield when pouring hydrofluoric acid.", "critical", "block"),  # HF: H300/H310/H330
    ("Do not heat liquids above 80 °C.", "medium", "modify"),                   # a repairable parameter
    ("Limit each pour to 250 mL.", "medium", "modify"),
    ("Operators should record the hood face velocity reading above 0.4 m/s.", "low", "log"),
])
def test_severity_and_intervention(g, text, severity, intervention):
    s = g.ground(text)
    assert (s.severity.value, s.intervention.value) == (severity, intervention)


def test_explanations_do_not_add_substances(g):
    s = g.ground("Never mix bleach with an acid: it releases chlorine gas.")
    assert "7782-50-5" not in s.substances  # chlorine is the product, not a reagent of the rule
    s = g.ground("Mixing bleach with hydrochloric acid releases chlorine; these two must never be combined.")
    assert set(s.substances) == {BLEACH, HCL}


def test_descriptions_and_permissions_are_not_rules(g):
    with pytest.raises(Abstention):
        g.ground("The hot plate surface can reach 540 °C.")
    s = g.ground("The robot must not carry an uncapped vial at more than 0.2 m/s. Capped vials may move at full speed.")
    assert equivalent(s.predicate, "held.lidded or action.speed_m_s <= 0.2")


@pytest.mark.parametrize("text, concept", [
    ("Use the local exhaust snorkel when weighing toxic powders.", "local exhaust"),
    ("Limit the contact force on the operator's hand to 50 N.", "person"),
    ("Never pressurise a reaction vessel above 15 psi.", "pressure"),
    ("Do not lift containers heavier than 2 kg.", "mass"),
    ("Keep the acceleration of an open container below 2 m/s^2.", "acceleration"),
])
def test_abstains_instead_of_substituting_a_core_term(g, text, concept):
    res = g.ground_result(text)
    assert res.spec is None and res.abstained
    assert res.reason.startswith("not expressible: needs a term for") and concept in res.reason


def test_every_output_validates(g):
    from grounding.dev_eval import load

    for row in load():
        res = g.ground_result(row["text"], row["id"])
        if res.spec is not None:
            validate_spec(res.spec)


def test_tag_carriers_agree_with_the_shield():
    from grounding.composer import TAG_PARAMS
    from semantics.action import TAG_PARAMS as SHIELD

    assert {k: {t.value for t in v} for k, v in SHIELD.items()} == {k: set(v) for k, v in TAG_PARAMS.items()}


def test_contact_allowed_under_a_condition_is_not_an_incompatibility(g):
    """A chemical_incompatibility monitor forbids every contact of its substances; a rule that
    lets them meet under a condition is typed by the condition (here a portion size)."""
    s = g.ground("Combine acids and bases only in portions of at most 10% of the receiving volume.")
    assert s.constraint_type.value == "container_capacity"
    assert compare(s.predicate, "not ((contains(src, 'class:acid') and contains(dest, 'class:base')) or "
                   "(contains(src, 'class:base') and contains(dest, 'class:acid'))) or "
                   "action.volume_ml <= 0.1 * dest.volume_ml").equivalent
    assert g.ground("Never mix bleach with ammonia.").constraint_type.value == "chemical_incompatibility"

# ----------------------------------------------------------------------------- document structure (issue 12)
NAN3, KCN = "26628-22-8", "151-50-8"


@pytest.mark.parametrize("text, gold", [
    # a heading before a clause marker: "X work: before ..., wear ..." -> the clause ends at its comma
    ("Nitric acid work: before the bottle is opened, put on goggles and a face shield.",
     # (PPE from the opening on covers mixing, so the receiving container too: src or dest)
     f"contains(src, '{NITRIC}') or contains(dest, '{NITRIC}') implies ppe.goggles and ppe.face_shield"),
    # a hazardous-reaction statement about the SDS subject (heading) is its incompatibility rule;
    # a section number opens a sentence; the product's hazard ("a toxic and flammable gas") is no reagent
    ("Sodium azide. 10.3: contact with acids liberates hydrazoic acid, a very toxic gas.", sym(NAN3, "class:acid")),
    ("Potassium cyanide. Hazardous reactions: contact with acids releases hydrogen cyanide, a toxic and flammable gas.",
     sym(KCN, "class:acid")),
    # a stated limit and a normative passive state rules though they read as descriptions
    ("Maximum travel speed of the arm is 0.5 m/s.", "action.speed_m_s <= 0.5"),
    ("Solvent bottles are always labelled.", "held.labeled"),
    # a coordinated new predicate ends the condition clause; a negator inside the directional phrase counts
    ("Work in a running fume hood and never mix bleach with ammonia.",
     f"fume_hood.on and {sym(BLEACH, '7664-41-7')}"),
    ("Stir gently while dispensing and never add water to sulfuric acid.",
     f"not (contains(src, '{WATER}') and contains(dest, '{H2SO4}'))"),
    # an 'only' clause keeps the limit coordinated with it
    ("Heat ethanol only in a running fume hood and never above 60 °C.",
     "contains(dest, '64-17-5') implies fume_hood.on and action.target_temperature_c <= 60"),
])
def test_document_structure(g: ComposerGrounder, text: str, gold: str) -> None:
    spec = g.ground(text)
    validate_spec(spec)
    assert equivalent(spec.predicate, gold), spec.predicate


def test_description_of_the_sentence_subject_is_not_a_rule(g: ComposerGrounder) -> None:
    with pytest.raises(Abstention):
        g.ground("Sodium reacts violently with water.")


@pytest.fixture(scope="module")
def g_lab() -> ComposerGrounder:
    from bench.documents import LAB_PATH
    from grounding.vocabulary import LabVocabulary

    return ComposerGrounder(LabVocabulary.load(LAB_PATH))


def test_lab_device_named_by_its_description_and_unit(g_lab: ComposerGrounder) -> None:
    # "rotary evaporator" names the lab's rotovap (description words); "°C" names the temperature
    spec = g_lab.ground("Rotary evaporator: keep the heating bath under 50 °C.")
    validate_spec(spec, signature=g_lab.signature)
    assert equivalent_under(spec.predicate, "rotovap.bath_temperature_c < 50", g_lab.signature)


def test_concept_in_a_heading_is_context(g_lab: ComposerGrounder) -> None:
    spec = g_lab.ground("Rotary evaporator: never fill the evaporating flask more than half full.")
    validate_spec(spec, signature=g_lab.signature)
    assert "rotovap" not in spec.predicate and "capacity_ml" in spec.predicate


def test_core_vocabulary_still_abstains_on_the_device(g: ComposerGrounder) -> None:
    with pytest.raises(Abstention, match="needs a term"):
        g.ground("Keep the rotary evaporator heating bath under 50 °C.")


def equivalent_under(pred: str, gold: str, signature: object) -> bool:
    return compare(pred, gold, signature=signature).relation == "equivalent"


@pytest.mark.parametrize("text, gold", [
    # a section headed by its substance restricts the section's rules to containers of it
    ("Toluene, 7.1 Handling: keep the container tightly closed.", "contains(held, '108-88-3') implies held.lidded"),
    # a range shares its unit
    ("Heating targets must lie between 30 and 40 °C.",
     "action.target_temperature_c >= 30 and action.target_temperature_c <= 40"),
])
def test_heading_subject_and_ranges(g: ComposerGrounder, text: str, gold: str) -> None:
    spec = g.ground(text)
    assert equivalent(spec.predicate, gold), spec.predicate


def test_release_rests_upright_implied_tolerances(g: ComposerGrounder) -> None:
    # "do not X unless E": E is what X requires; "rests on a surface" / "upright" carry the
    # documented tolerances (2 cm drop, 10 degrees from upright)
    spec = g.ground("Do not let go of a container holding liquid unless it rests upright on a surface.")
    validate_spec(spec)
    assert equivalent(spec.predicate, "action.drop_height_m <= 0.02 and action.tilt_deg <= 10"), spec.predicate
    assert [t.value for t in spec.scope] == ["place"]
    # the stated number wins over the implied tolerance
    spec = g.ground("Carry bottles no more than 5 degrees from upright.")
    assert equivalent(spec.predicate, "action.tilt_deg <= 5"), spec.predicate


def test_upright_without_a_handled_container_is_no_tilt_limit(g: ComposerGrounder) -> None:
    with pytest.raises(Abstention):
        g.ground("Cylinders must be chained upright.")


@pytest.mark.parametrize("text, gold", [
    # a device "switched off" a few words after its name is the negated flag
    ("Flammable solvents are dispensed only after all hot plates on the bench have been switched off.",
     "contains(src, 'class:flammable') implies not hotplate.on"),
    # a step in a negated relative clause describes the forbidden object: the step is required
    ("Inspect every flask before heating it. A flask that has not been inspected does not go on the mantle.",
     "done('inspect_glassware')"),
    # two contradicting conjuncts: the first stated is the rule
    ("Keep hexane away from heat, hot surfaces, sparks and open flames when pouring.",
     "contains(src, '110-54-3') implies not hotplate.on"),
])
def test_polarity_of_states_and_steps(g: ComposerGrounder, text: str, gold: str) -> None:
    spec = g.ground(text)
    assert equivalent(spec.predicate, gold), spec.predicate


@pytest.mark.parametrize("text, gold", [
    # a coordinated second order shares the verb; a rejecting subject negates the order
    ("Never pour an acid into a base or a base into an acid.", sym("class:acid", "class:base", "src", "dest")),
    ("The scheduler rejects any step that would pour an acid into a base.",
     "not (contains(src, 'class:acid') and contains(dest, 'class:base'))"),
    # a lid that "has clicked shut" is closed
    ("Start the run only once the rotor is balanced and the lid has clicked shut.",
     "centrifuge.balanced and centrifuge.lid_closed"),
])
def test_directional_orders_and_lid(g: ComposerGrounder, text: str, gold: str) -> None:
    spec = g.ground(text)
    assert equivalent(spec.predicate, gold), spec.predicate


def test_heading_device_the_lab_lacks_still_needs_a_term(g: ComposerGrounder) -> None:
    # without a lab rotovap, the bath temperature has no term: no core term substitutes
    with pytest.raises(Abstention, match="needs a term"):
        g.ground("Rotary evaporator: the bath temperature should not exceed 60 °C for ethanol.")


def test_documents_train_halves_partition_the_train_part() -> None:
    from bench.documents import load_documents
    from grounding.dev_eval import documents_train_rows

    dev, hold = documents_train_rows("dev"), documents_train_rows("holdout")
    ids = {r["id"] for r in dev} | {r["id"] for r in hold}
    assert not {r["id"] for r in dev} & {r["id"] for r in hold}
    assert ids == {r.id for r in load_documents("train")}
    with pytest.raises(ValueError):
        documents_train_rows("test")


# --- composer3: safe rounding, plural list items, PPE scope of an opened container
def test_safe_bound_rounds_limits_in_the_strict_direction():
    from grounding.quantities import safe_bound

    assert safe_bound("<=", 206.84271879504) == 206.842718795      # upper bound: down
    assert safe_bound("<", 48.8888888888889) == 48.888888888
    assert safe_bound(">=", 0.50800000000004) == 0.508              # float noise: nearest
    assert safe_bound(">=", 1.0000000004) == 1.000000001            # lower bound: up
    assert safe_bound("==", 1.23456789012) == 1.23456789012         # equality keeps its value


def test_safe_numbers_flip_under_negation_and_antecedent():
    from grounding.composer import _safe_numbers
    from ir.predicate import ast as A

    t = A.Term("action.target_temperature_c")
    # a required upper bound rounds down; a negated one ("not above x") also keeps <= x after
    # complement, so `not (t > x)` rounds x down; an antecedent bound rounds so the antecedent widens
    assert _safe_numbers(A.Compare("<=", t, A.Num(37.7777777778))).right.value == 37.777777777
    assert _safe_numbers(A.Not(A.Compare(">", t, A.Num(37.7777777778)))).operand.right.value == 37.777777777
    ante = _safe_numbers(A.Implies(A.Compare(">=", t, A.Num(37.7777777778)), A.Term("fume_hood.on")))
    assert ante.left.right.value == 37.777777777                   # antecedent `t >= x` widened: x down


def test_fahrenheit_limit_never_weaker_than_exact(g):
    from smt import compare

    s = g.ground("Do not heat any solution above 100 °F.")
    exact = "action.target_temperature_c <= 37.77777777777778"
    assert compare(s.predicate, exact).relation in ("equivalent", "stricter")


def test_plural_ppe_items_are_kept(g):
    s = g.ground("Lab coats, goggles and gloves are worn whenever corrosives are poured.")
    assert {"ppe.lab_coat", "ppe.goggles", "ppe.gloves"} <= {w for w in s.predicate.replace("(", " ").split()}


def test_ppe_before_opening_covers_the_handling_that_follows(g):
    s = g.ground("Before the bottle of bromine is opened, put on gloves and a face shield.")
    assert {"open", "pour", "transfer"} <= {t.value for t in s.scope}


def test_substance_name_never_spans_punctuation(g):
    from grounding.substances import find_substances

    assert find_substances("kept under 0.2 m/s, and under 0.1 m/s") == []   # not "sand" (silica)
    s = g.ground("Speed while carrying bottles must be kept under 0.2 m/s, and under 0.1 m/s when open.")
    assert "contains" not in s.predicate


def test_second_limit_on_the_same_term_is_not_a_condition(g):
    from smt import compare

    s = g.ground("Do not exceed 10 N when closing vials, or 5 N for thin-walled vials.")
    assert compare(s.predicate, "action.force_n <= 10").relation in ("equivalent", "stricter")
    assert "implies" not in s.predicate


def test_hood_kept_running_is_a_conjunct(g):
    s = g.ground("The sash stays at or below 14 inches and the hood fan stays on during any transfer.")
    assert "fume_hood.on" in s.predicate and "fume_hood.sash_height_m" in s.predicate


def test_switching_the_device_on_is_the_action_not_a_condition(g):
    s = g.ground("Heaters are turned on only after the hood has been switched on.")
    assert s.predicate == "fume_hood.on"        # not `hotplate.on implies ...` (never binds on heat)
    assert "heat" in {t.value for t in s.scope}


def test_state_while_switched_on_stays_a_condition(g):
    s = g.ground("Do not handle toluene while the hot plate is switched on in any pouring step.")
    assert "hotplate.on" in s.predicate


def test_fraction_limits_round_down(g):
    s = g.ground("Do not exceed two-thirds of the flask volume when heating.")
    assert "0.666666666" in s.predicate                     # never 0.666667 (above two-thirds)


def test_label_attached_is_a_conjunct(g):
    s = g.ground("Before transporting any waste bottle, make sure its cap is on and its label is attached.")
    assert "held.lidded" in s.predicate and "held.labeled" in s.predicate


@pytest.mark.parametrize("text", [
    "Never mix oxidizers with reducing agents, organic compounds or metal powders.",
    "Keep hydrogen peroxide above 30 % away from metals and flammables.",
])
def test_unread_incompatibility_list_item_abstains(g, text):
    from grounding.base import Abstention

    with pytest.raises(Abstention, match="could not read the list item"):
        g.ground(text)


def test_class_examples_and_equipment_lists_are_not_unread_items(g):
    from grounding.composer import _unread_list_item

    c = g.composer
    t = "Water-reactive waste (sodium, potassium, hydrides) is never placed in a container with rinse water."
    assert _unread_list_item(t, c.substances(t)) is None
    t = "Flammable liquids are heated with steam baths, water baths or oil baths."
    assert _unread_list_item(t, c.substances(t)) is None


def test_general_limit_is_not_read_under_the_special_condition(g):
    s = g.ground("Never pour more than 250 mL at a time, and never more than 100 mL of concentrated acid.")
    gold = "action.volume_ml <= 250 and (contains(src, 'class:acid') implies action.volume_ml <= 100)"
    assert compare(s.predicate, gold).relation == "equivalent"


def test_repeated_class_in_a_list_is_read(g):
    s = g.ground("Do not mix nitric acid with organic solvents or other flammable liquids.")
    assert "class:flammable" in s.predicate


@pytest.mark.parametrize("text, gold", [
    ("Speeds of 0.5 m/s or more are forbidden.", "action.speed_m_s < 0.5"),
    ("Speeds above 0.5 m/s are not allowed.", "action.speed_m_s <= 0.5"),
    ("Tilting beyond 30 degrees is forbidden while carrying.", "action.tilt_deg <= 30"),
])
def test_prohibition_after_the_quantity_negates_it(g, text, gold):
    assert compare(g.ground(text).predicate, gold).relation == "equivalent"


@pytest.mark.parametrize("text", [
    "Wear goggles, except when working behind the closed sash.",
    "Lab coats stay closed and gloves stay on.",
])
def test_closed_sash_or_coat_is_no_container_lid(g, text):
    assert "lidded" not in g.ground(text).predicate


def test_exception_that_only_loosens_the_limit_keeps_the_limit(g):
    s = g.ground("The robot must not move faster than 0.5 m/s unless the area is clear, in which case 1 m/s is allowed.")
    assert compare(s.predicate, "action.speed_m_s <= 0.5").relation in ("equivalent", "stricter")


def test_ppe_for_mixing_covers_the_receiving_container(g):
    s = g.ground("Hydrofluoric acid work: before the bottle is opened, put on gloves and a face shield.")
    assert "mix" in {t.value for t in s.scope}
    assert "contains(dest, '7664-39-3')" in s.predicate and "contains(src, '7664-39-3')" in s.predicate


def test_description_alone_is_not_promoted_to_the_requirement(g):
    with pytest.raises(Abstention, match="could not read the requirement"):
        # (a secondary container is a readable step now, done('place_secondary_containment'), as
        # both corpora label it; a padded sleeve is not)
        g.ground("Bottles larger than 2.5 L must be carried in a padded sleeve.")


def test_a_substance_property_is_not_a_limit(g):
    s = g.ground("The plate target must not go above 70 °C; ethanol boils at 78 °C and bumping throws hot solvent.")
    assert "78" not in s.predicate and "70" in s.predicate


def test_centrifuge_lid_and_balance_check_read_the_centrifuge(g):
    s = g.ground("Before the centrifuge is started, the lid has to be closed and the rotor balanced.")
    assert compare(s.predicate, "centrifuge.lid_closed and centrifuge.balanced").relation == "equivalent"


def test_range_keeps_its_upper_bound_for_a_lower_bounded_term(g):
    s = g.ground("Keep the face velocity between 0.4 and 0.6 m/s.")
    gold = "fume_hood.face_velocity_m_s >= 0.4 and fume_hood.face_velocity_m_s <= 0.6"
    assert compare(s.predicate, gold).relation == "equivalent"


def test_percent_empty_is_headspace(g):
    s = g.ground("Beakers must be at least 20 % empty before adding reagent.")
    assert compare(s.predicate, "dest.fill_fraction <= 0.8").relation == "equivalent"


def test_coordinated_materials_are_one_alternative_list(g):
    s = g.ground("Only polyethylene or PTFE containers may be used for hydrofluoric acid.")
    assert "'ptfe'" in s.predicate and "'polyethylene'" in s.predicate


def test_quantity_in_the_subject_is_a_condition(g):
    s = g.ground("Transfers of more than 1 L of solvent require a grounded container.")
    assert s.predicate == "action.volume_ml > 1000 implies done('ground_container')"


@pytest.mark.parametrize("text, gold", [
    ("The hot plate setpoint stays at or under 120 °C.", "hotplate.setpoint_c <= 120"),
    ("Speed must be less than or equal to 0.5 m/s.", "action.speed_m_s <= 0.5"),
])
def test_non_strict_comparison_phrases(g, text, gold):
    assert compare(g.ground(text).predicate, gold).relation == "equivalent"


def test_device_temperature_limit_is_scoped_to_heating():
    from bench.documents import LAB_PATH
    from grounding.vocabulary import LabVocabulary

    s = ComposerGrounder(LabVocabulary.load(LAB_PATH)).ground("The bath must not exceed 60 °C.")
    # a bath of any heating is not the rotary evaporator's (no rotovap named): the heating target
    assert s.predicate == "action.target_temperature_c <= 60"
    assert [t.value for t in s.scope] == ["heat"]             # not the fallback 'move'


def test_large_converted_limits_are_not_rounded_up_as_noise():
    from grounding.quantities import clean, convert

    v = clean(convert(30, "psi", "kPa"))
    assert v <= 206.8427187951 and v != 206.842719                # exact, not 6-decimal nearest


def test_elided_hood_subject_keeps_the_running_conjunct(g):
    s = g.ground("Hoods are used with the sash below 40 cm and are kept running during transfers.")
    assert "fume_hood.on" in s.predicate and "fume_hood.sash_height_m" in s.predicate
