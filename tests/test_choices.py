"""The choices record (data/grid_s1/choices.yaml) and its validating loader."""
from __future__ import annotations

import copy

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from synth.core.errors import DataFileError
from synth.fitting.choices import REQUIRED, SETS, Choice, choices_by_set, choices_table, load_choices

GOOD = {"id": "default-model", "choice": "The default model", "value": "dominance", "alternatives": ["inertia"],
        "figure": "outer r 0.851 against 0.72", "set": "dev", "where": "coarticulation.DEFAULT_MODEL"}


def _write(tmp_path, doc):
    path = tmp_path / "choices.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    return path


def _doc(*entries):
    return {"format": "musclemouth-choices", "version": 1, "choices": [copy.deepcopy(e) for e in entries]}


def test_the_packaged_record_loads_and_names_the_dev_choices():
    choices = load_choices()
    assert all(isinstance(c, Choice) for c in choices) and len(choices) >= 40
    by_id = {c.id: c for c in choices}
    # the choices the issue names as made on the 40 "held-out" utterances are recorded as dev
    for key in ("default-model", "shift-probes", "activation-rise-20ms"):
        assert by_id[key].set == "dev"
    assert {c.set for c in choices} <= set(SETS)
    table = choices_table(choices)
    assert table.count("\n") == len(choices) + 2 and "| dominance | dev |" in table
    dev = choices_table(choices, sets=("dev",))
    assert dev.count("\n") == sum(c.set == "dev" for c in choices) + 2 and "| hand-set |" not in dev
    summary = choices_by_set(choices)
    n_dev = sum(c.set == "dev" for c in choices)
    assert f"| dev | {n_dev} | " in summary and "| cv | 1 | alternation-result |" in summary


def test_a_good_entry_loads(tmp_path):
    (c,) = load_choices(_write(tmp_path, _doc(GOOD)))
    assert c == Choice(**{**GOOD, "alternatives": ("inertia",)})


@pytest.mark.parametrize("change, expected", [
    ({"set": "held-out"}, "set 'held-out'; expected one of fitting, fitting-subset, cv, dev, hand-set, literature"),
    ({"set": None}, "set None; expected a non-empty string"),
    ({"figure": ""}, "figure ''; expected a non-empty string"),
    ({"alternatives": "inertia"}, "alternatives 'inertia'; expected a list of non-empty strings"),
    ({"alternatives": ["inertia", ""]}, "expected a list of non-empty strings"),
    ({"value": 0.3}, "value 0.3; expected a non-empty string"),
    ({"chosen_on": "dev"}, "unknown key(s) 'chosen_on'; expected the keys id, choice, value"),
    ({"note": 3}, "note 3; expected a non-empty string"),
])
def test_a_bad_field_is_an_error_naming_the_entry_and_what_was_expected(tmp_path, change, expected):
    entry = {**GOOD, **change}
    with pytest.raises(DataFileError) as err:
        load_choices(_write(tmp_path, _doc(GOOD | {"id": "first"}, entry)))
    assert "choice 1 ('default-model')" in str(err.value) and expected in str(err.value)


@settings(max_examples=25, deadline=None)
@given(st.sets(st.sampled_from(REQUIRED), min_size=1))
def test_any_missing_required_key_is_named(tmp_path_factory, missing):
    entry = {k: v for k, v in GOOD.items() if k not in missing}
    with pytest.raises(DataFileError) as err:
        load_choices(_write(tmp_path_factory.mktemp("c"), _doc(entry)))
    named = str(err.value).split("missing ")[1].split(";")[0].split(", ")
    assert set(named) == set(missing)


@pytest.mark.parametrize("doc, expected", [
    (_doc(GOOD, GOOD), "id 'default-model' is used twice; expected unique ids"),
    ({**_doc(GOOD), "format": "musclemouth-visemes"}, "is not one of musclemouth-choices"),
    ({**_doc(GOOD), "version": 2}, "version 2; expected 1"),
    ({**_doc(GOOD), "choices": []}, "expected a non-empty list of entries"),
    ({**_doc(GOOD), "extra": 1}, "unknown key 'extra'"),
    (_doc("just a string"), "choice 0 is str 'just a string'; expected a mapping with the keys id"),
])
def test_a_bad_file_is_an_error(tmp_path, doc, expected):
    with pytest.raises(DataFileError) as err:
        load_choices(_write(tmp_path, doc))
    assert expected in str(err.value)


def test_the_docs_table_is_the_record():
    """docs/fidelity.md shows choices_by_set of the packaged record, not a stale copy."""
    from pathlib import Path
    docs = (Path(__file__).resolve().parents[1] / "docs" / "fidelity.md").read_text(encoding="utf-8")
    assert choices_by_set(load_choices()) in docs
