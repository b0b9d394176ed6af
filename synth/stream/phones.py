"""Phones as a speech engine emits them: :class:`~synth.core.timeline.Phone` objects,
``(phoneme, start_s, end_s[, stress[, word]])`` tuples, or the timeline JSON's phone objects.
"""
from __future__ import annotations

import math
from typing import Mapping

from ..core.errors import InputError
from ..core.timeline import SILENCE, Phone


def phone_from_json(obj: Mapping) -> Phone:
    """A :class:`Phone` from a phone object of the project's timeline JSON.

    Parameters
    ----------
    obj : mapping
        ``{"phoneme": "AA", "start_s": 0.12, "end_s": 0.25}``, optionally with ``"stress"``
        (0, 1, 2 or null) and ``"word"`` (string or null).  The phoneme is ARPAbet in any case,
        optionally with a stress digit (``"aa1"``: stress 1 unless ``"stress"`` says otherwise),
        or ``"sil"``.  Other keys are ignored.

    Raises
    ------
    InputError
        A missing or mistyped field, a non-finite time, an unknown phoneme, ``end_s < start_s``.
    """
    if not isinstance(obj, Mapping):
        raise InputError(f"phone {_short(obj)} is a {type(obj).__name__}; expected an object with "
                         "phoneme, start_s, end_s")
    label = obj.get("phoneme")
    if not isinstance(label, str) or not label:
        raise InputError(f"phone {_short(obj)}: phoneme is {_short(label)}; expected an ARPAbet string or 'sil'")
    times = []
    for key in ("start_s", "end_s"):
        value = obj.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(f"phone {_short(obj)}: {key} is {_short(value)}; expected a finite number of seconds")
        times.append(float(value))
    stress = obj.get("stress")
    if stress is not None and (isinstance(stress, bool) or stress not in (0, 1, 2)):
        raise InputError(f"phone {_short(obj)}: stress is {_short(stress)}; expected 0, 1, 2 or null")
    word = obj.get("word")
    if word is not None and not isinstance(word, str):
        raise InputError(f"phone {_short(obj)}: word is {_short(word)}; expected a string or null")
    phoneme = label.strip()
    if phoneme.lower() == SILENCE:
        phoneme = SILENCE
    else:
        phoneme = phoneme.upper()
        if len(phoneme) > 1 and phoneme[-1] in "012":
            if stress is None:
                stress = int(phoneme[-1])
            phoneme = phoneme[:-1]
    return Phone(phoneme, times[0], times[1], stress, word)


def _short(value: object, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def as_phone(item: object) -> Phone:
    """A :class:`Phone` from a Phone, a ``(phoneme, start_s, end_s[, stress[, word]])`` tuple or
    list, or a timeline-JSON phone object (:func:`phone_from_json`).

    Raises
    ------
    InputError
        Anything else, non-numeric times, or a phone object :func:`phone_from_json` refuses.
    """
    if isinstance(item, Phone):
        return item
    if isinstance(item, Mapping):
        return phone_from_json(item)
    if isinstance(item, (tuple, list)) and 3 <= len(item) <= 5 and isinstance(item[0], str):
        try:
            start_s, end_s = float(item[1]), float(item[2])
        except (TypeError, ValueError) as exc:
            raise InputError(f"phone {_short(item)} has non-numeric times; expected "
                             "(phoneme, start_s, end_s[, stress[, word]])") from exc
        return Phone(item[0], start_s, end_s, *item[3:])
    raise InputError(f"phone {_short(item)} is not usable; expected a Phone, a (phoneme, start_s, end_s) "
                     "tuple or a phone object {'phoneme', 'start_s', 'end_s'}")
