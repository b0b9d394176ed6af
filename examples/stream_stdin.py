#!/usr/bin/env python3
"""Stream mouth postures as JSON lines while a phoneme timeline arrives on stdin.

    printf '%s\\n' '{"phoneme": "HH", "start_s": 0.0, "end_s": 0.07}' \\
        '{"phoneme": "AH1", "start_s": 0.07, "end_s": 0.21}' '{"end": true}' \\
        | python examples/stream_stdin.py --fps 30

This is the DECface arrangement (Waters & Levergood 1994): a speech engine emits phonemes with
their timing as it speaks, and the face follows on the audio clock (:class:`synth.stream.animator.Animator`).

Input: one JSON value per line, in time order (blank lines are skipped):

``{"phoneme": "AA", "start_s": 0.12, "end_s": 0.25}``
    One phone.  Optional ``"stress"`` (0, 1, 2 or null) and ``"word"`` (string or null): these
    are exactly the phone objects of the project's timeline JSON (``say --export-timeline``).
    ``phoneme`` is ARPAbet in any case, with an optional stress digit (``"AH1"``), or
    ``"sil"``; times are seconds on the audio clock.  Other keys are ignored.
``[{...}, {...}]`` or ``{"phones": [...], ...}``
    Several phones at once (so a whole timeline JSON document on one line is accepted).
``{"end": true}``
    End of input; end of file does the same.

Output: one JSON object per line per video frame, at ``k / fps`` (k = 0, 1, ...) until the
timeline's end::

    {"time_s": 0.0333, "points_mm": {"corner_left": [x, y], ...}, "phoneme": "AH", "final": true}

with the seven points of ``synth.core.landmarks.POINT_NAMES`` in model millimetres (x to the image
right, y up), the phoneme heard at that instant (``"sil"`` outside phones) and whether the
posture is final (no later input can change it).  The integration grid is the frame rate, so
the postures are exactly those of ``synth.stream.animator.Animator(timeline, grid_hz=N)`` given the whole
timeline (with ``options=Options(expression=...)`` under ``--expression``): the stream's rule,
each viseme switched on at its phone's onset, P, B and M pressing (``say``'s default blend
looks further ahead; README, "Streaming").

Pacing:

default
    As fast as the input allows: a frame is written as soon as its posture is final (its time
    is at least ``--lookahead-s`` before the latest phone's start), the rest when the input
    ends; every line has ``"final": true``.
``--realtime``
    Frames are written on the wall clock, frame k at ``k / fps`` after the first input line
    arrives (plus ``--delay-s``), whatever the input does.  A phone that arrives less than
    ``--lookahead-s`` before it is heard leaves the frames before its arrival provisional
    (``"final": false``); the next frames catch up.  While the input is open the clock runs on
    (the last phone held), so frames may go past the timeline's end; once the input ends, so
    does the output.  A frame is never skipped: if the machine cannot keep up, frames fall
    behind the clock.

Exit status: 0; 2 for bad input or options (the message on stderr names the line); 1 if the
model fails.
"""
from __future__ import annotations

import argparse
import json
import logging
import os
import queue
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # runnable from a checkout

from synth.output import video  # noqa: E402
from synth.core.errors import InputError, SynthError                  # noqa: E402
from synth.articulation.expressions import parse_expression                   # noqa: E402
from synth.core.landmarks import POINT_NAMES
from synth.pipeline import Options                               # noqa: E402
from synth.stream.animator import DEFAULT_LOOKAHEAD_S, Animator  # noqa: E402
from synth.stream.phones import phone_from_json                   # noqa: E402

PROG = "stream_stdin"
END = "end"


def _reject_constant(name: str):
    raise ValueError(f"{name} is not a number")


def parse_line(text: str, lineno: int):
    """One input line -> a list of Phones, :data:`END`, or None for a blank line."""
    text = text.strip()
    if not text:
        return None
    try:
        value = json.loads(text, parse_constant=_reject_constant)
    except ValueError as exc:
        raise InputError(f"line {lineno}: {text[:60]!r} is not JSON ({exc}); expected a phone object, "
                         'a list of them or {"end": true}') from exc
    if isinstance(value, dict) and "end" in value:
        if value != {"end": True}:
            raise InputError(f'line {lineno}: {text[:60]!r}: expected exactly {{"end": true}} to end the input')
        return END
    if isinstance(value, dict) and "phones" in value:
        value = value["phones"]
        if not isinstance(value, list):
            raise InputError(f"line {lineno}: 'phones' is a {type(value).__name__}; expected a list of phones")
    items = value if isinstance(value, list) else [value]
    try:
        return [phone_from_json(item) for item in items]
    except InputError as exc:
        raise InputError(f"line {lineno}: {exc}") from exc


def posture_line(posture) -> str:
    return json.dumps({
        "time_s": posture.time_s,
        "points_mm": {n: [float(x), float(y)] for n, (x, y) in zip(POINT_NAMES, posture.points_mm)},
        "phoneme": posture.phoneme,
        "final": bool(posture.final),
    })


class Writer:
    """Frame k at k / fps, in order, to stdout."""

    def __init__(self, anim: Animator, fps: float, out):
        self.anim, self.fps, self.out, self.k = anim, fps, out, 0

    def write_next(self) -> None:
        self.out.write(posture_line(self.anim.posture_at(self.k / self.fps)) + "\n")
        self.k += 1

    def done(self) -> bool:
        end = self.anim.duration_s
        return end is not None and self.k >= video.video_frame_count(end, fps=self.fps)


def apply(anim: Animator, event) -> None:
    if isinstance(event, BaseException):
        raise event
    if event == END:
        anim.close()
    else:
        anim.append_phones(event)


def write_final(anim: Animator, writer: Writer) -> None:
    """Write every frame whose posture is final by now (examples/stream_recording.py too)."""
    while writer.k / writer.fps <= anim.final_until_s:
        writer.write_next()
    writer.out.flush()


def write_rest(anim: Animator, writer: Writer) -> None:
    """End of input: close the Animator and write the remaining frames."""
    anim.close()
    while not writer.done():
        writer.write_next()
    writer.out.flush()


def run_as_fast_as_input(anim: Animator, writer: Writer, lines) -> None:
    for lineno, line in enumerate(lines, 1):
        event = parse_line(line, lineno)
        if event is None:
            continue
        apply(anim, event)
        if event == END:
            break
        write_final(anim, writer)
    write_rest(anim, writer)


def run_realtime(anim: Animator, writer: Writer, stdin, delay_s: float) -> None:
    events: queue.Queue = queue.Queue()

    def read() -> None:
        # the input blocks; a thread reads it and the main thread keeps the clock
        try:
            for lineno, line in enumerate(iter(stdin.readline, ""), 1):
                event = parse_line(line, lineno)
                if event is not None:
                    events.put(event)
                    if event == END:
                        return
            events.put(END)
        except BaseException as exc:   # handed to the main thread, which reports it
            events.put(exc)

    threading.Thread(target=read, name="stdin-reader", daemon=True).start()
    apply(anim, events.get())
    t0 = time.monotonic() + delay_s
    while not writer.done():
        due = t0 + writer.k / writer.fps
        while True:
            wait = due - time.monotonic()
            try:
                event = events.get(timeout=wait) if wait > 0 else events.get_nowait()
            except queue.Empty:
                break
            apply(anim, event)
        writer.write_next()
        writer.out.flush()


def add_stream_arguments(parser: argparse.ArgumentParser) -> None:
    """The options every posture stream takes: frame rate, look-ahead, expression, verbosity."""
    parser.add_argument("--fps", type=float, default=30.0, help="frame rate, 1-240 (default 30)")
    parser.add_argument("--lookahead-s", type=float, default=DEFAULT_LOOKAHEAD_S,
                        help=f"the model's look-ahead bound (default {DEFAULT_LOOKAHEAD_S})")
    parser.add_argument("--expression", metavar="NAME=W,...", default="",
                        help="speak through expressions, as say --expression (e.g. smile=0.4)")
    parser.add_argument("-v", "--verbose", action="store_true", help="log late phones and re-simulations")


def stream_animator(args: argparse.Namespace) -> tuple[Animator, Writer]:
    """The Animator and the stdout Writer of :func:`add_stream_arguments`' options."""
    if not (video.MIN_FPS <= args.fps <= video.MAX_FPS):
        raise InputError(f"--fps {args.fps} is out of range; expected {video.MIN_FPS} to {video.MAX_FPS}")
    # the grid at the frame rate: every frame on it, so each costs what a video frame does
    options = Options(expression=parse_expression(args.expression))
    anim = Animator(options=options, lookahead_s=args.lookahead_s, grid_hz=args.fps)
    return anim, Writer(anim, args.fps, sys.stdout)


def run_stream(prog: str, args: argparse.Namespace, body) -> int:
    """Run ``body()`` with the exit statuses of the module docstring; the status."""
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format=f"{prog}: %(levelname)s: %(message)s")
    try:
        body()
    except InputError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except SynthError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:
        # the reader went away (e.g. `| head`): stop quietly, and keep Python from
        # complaining again when it flushes stdout at exit
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        return 130
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_stream_arguments(parser)
    parser.add_argument("--realtime", action="store_true", help="pace frames to the wall clock")
    parser.add_argument("--delay-s", type=float, default=0.0,
                        help="with --realtime: start the clock this long after the first input line")
    args = parser.parse_args(argv)

    def body() -> None:
        if not args.delay_s >= 0:
            raise InputError(f"--delay-s {args.delay_s} is negative; expected seconds >= 0")
        anim, writer = stream_animator(args)
        if args.realtime:
            run_realtime(anim, writer, sys.stdin, args.delay_s)
        else:
            run_as_fast_as_input(anim, writer, iter(sys.stdin.readline, ""))

    return run_stream(PROG, args, body)


if __name__ == "__main__":
    sys.exit(main())
