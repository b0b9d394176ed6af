"""The pairing behind bench/align_accuracy.py's onset figures (bench/align_refs.py)."""
import numpy as np

from bench.align_refs import onset_figures, pair_onsets


def test_pairing_skips_insertions_and_deletions():
    ref = (("DH", 1.00), ("IH", 1.05), ("S", 1.10), ("IH", 1.20), ("Z", 1.25))
    # ours: an extra phone after DH, the first IH as AH (substitution), the second IH missing
    ours = (("DH", 1.01), ("N", 1.03), ("AH", 1.06), ("S", 1.13), ("Z", 1.30))
    err, labels, matches = pair_onsets(ours, ref)
    assert labels == ["DH", "IH", "S", "Z"]
    assert np.allclose(err, [0.01, 0.01, 0.03, 0.05])
    assert matches == 3


def test_figures_count_the_tolerances_inclusively():
    f = onset_figures(np.array([0.0, -0.02, 0.03, 0.041]))
    assert (f["n"], f["w20"], f["w40"]) == (4, 50.0, 75.0)
    assert np.isclose(f["median_ms"], 25.0)
