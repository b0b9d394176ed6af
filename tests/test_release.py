"""The bilabial release measure (synth.fitting.release)."""
from __future__ import annotations

import numpy as np
import pytest

from synth.core.errors import InputError
from synth.core.timeline import Phone, Timeline
from synth.fitting.release import release_errors_ms, release_time_s

T = np.arange(10) * 0.04   # 25 fps


@pytest.mark.parametrize("aperture, start_s, end_s, expected_s", [
    # closed over frames 3-5 (the phone 0.12-0.20), opens at frame 6
    ([5, 4, 2, 0.2, 0.1, 0.3, 1.0, 3, 5, 6], 0.12, 0.20, 0.24),
    # a flicker inside the closure (frame 4 at 0.6) is not the release: the last closed frame is
    ([5, 4, 2, 0.2, 0.6, 0.3, 1.0, 3, 5, 6], 0.12, 0.20, 0.24),
    # the lips stay closed past the phone's end: released where they part
    ([5, 4, 2, 0.2, 0.1, 0.3, 0.4, 0.5, 0.51, 6], 0.12, 0.20, 0.32),
    # a phone shorter than a frame (0.13-0.15) still finds frame 3 within the margin
    ([5, 4, 2, 0.2, 0.9, 3, 4, 5, 5, 6], 0.13, 0.15, 0.16),
    # never closed inside the phone: no release
    ([5, 4, 2, 0.7, 0.6, 0.3, 1.0, 3, 5, 6], 0.12, 0.16, np.nan),
    # closed and never open again: no release
    ([5, 4, 2, 0.2, 0.1, 0.3, 0.2, 0.1, 0.0, 0.0], 0.12, 0.20, np.nan),
])
def test_release_is_the_first_open_frame_after_the_last_closed_one(aperture, start_s, end_s, expected_s):
    got = release_time_s(T, np.array(aperture, float), start_s, end_s)
    if np.isnan(expected_s):
        assert np.isnan(got)
    else:
        assert got == pytest.approx(expected_s)


def test_release_errors_are_model_minus_speaker_per_bilabial():
    tl = Timeline([Phone("sil", 0.0, 0.1), Phone("B", 0.1, 0.2), Phone("AA", 0.2, 0.3), Phone("M", 0.3, 0.36)])
    speaker = np.array([5, 5, 5, 0.2, 0.1, 1.0, 3, 3, 0.2, 2], float)    # B opens at 0.20, M at 0.36
    model = np.array([5, 5, 0.4, 0.1, 0.1, 0.3, 2, 3, 0.2, 0.3], float)   # B at 0.24, M never
    err = release_errors_ms(tl, T, model, speaker)
    assert err.shape == (2,)
    assert err[0] == pytest.approx(40.0) and np.isnan(err[1])


@pytest.mark.parametrize("times, aperture", [(T, np.zeros(9)), (T[::-1], np.zeros(10)), (T[None], np.zeros((1, 10)))])
def test_bad_frames_are_an_input_error(times, aperture):
    with pytest.raises(InputError):
        release_time_s(times, aperture, 0.1, 0.2)
