"""Masked sentence skeletons and nearest-neighbour similarity."""

from __future__ import annotations

import pytest

from bench.skeleton import mask, nearest_neighbour, sentences, similarity_report, skeleton, skeleton_overlap, skeletons


def test_fillers_masked_so_frames_compare():
    a = skeleton("Do not mix hydrochloric acid with sodium hypochlorite during transfer operations.")
    b = skeleton("Do not mix HNO3 with acetone during pouring operations.")
    assert a == b == "do not <act> <sub> with <sub> during <act> operations"
    assert skeleton("Keep the sash below 18-inch.") == skeleton("Keep the sash below 0.45 m.")
    assert skeleton("Fill to two-thirds.") == skeleton("Fill to 90 %.")


def test_lists_collapse_and_no_is_not_a_formula():
    assert skeleton("Wear gloves, goggles and a face shield.") == skeleton("Wear gloves.")
    assert "no more than" in skeleton("Fill no more than 10 gallons.")
    assert "<sub>" in mask("Never add NO to the flask")


def test_sentences_and_heading_fragments():
    assert sentences("Ethyl acetate. Store cool; keep closed.") == ["Ethyl acetate.", "Store cool;", "keep closed."]
    assert skeletons("Ethyl acetate. Reactivity: keep it away from heat sources.") == {
        "keep it away from <act> sources"}


def test_overlap_and_nearest_neighbour():
    train = ["Do not mix acetone with nitric acid.", "Wear goggles when pouring acids."]
    test = ["Do not mix ethanol with bleach.", "The centrifuge lid stays latched during runs."]
    assert skeleton_overlap(test, train) == pytest.approx(50.0)
    nn = nearest_neighbour(test + [train[1]], train)
    assert nn[2] == pytest.approx(1.0) and nn[1] < 0.3
    rep = similarity_report(test, train)
    assert set(rep) == {"nn_mean", "nn_median", "nn_p90", "nn_ge_0_8", "skeleton_seen"}
    assert nearest_neighbour([], train) == [] and similarity_report([], train)["nn_mean"] == 0.0
