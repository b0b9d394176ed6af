#!/usr/bin/env python3
"""Stream mouth postures as JSON lines while a recording is recognised as if it were live.

    python examples/stream_recording.py take.wav --fps 25            # at the recording's pace
    python examples/stream_recording.py take.wav --fast              # as fast as it decodes
    python examples/stream_recording.py take.wav --text "the words"  # align a known text live

The recording (any file ``say --audio`` reads) is decoded to 16 kHz mono and handed to
:class:`synth.speech.recognize.LiveRecognizer` one block at a time (``--block-ms``), each block
only once the wall clock has reached its end, as a microphone would deliver it (``--fast`` skips
the waiting).  Every phone the recogniser makes final goes to
:class:`synth.stream.animator.Animator` with the look-ahead it documents (``--lookahead-s``,
default :data:`synth.stream.animator.DEFAULT_LOOKAHEAD_S`); every frame whose posture is final is
printed at once, the rest when the recording ends.

Output: the lines of examples/stream_stdin.py (shared with it), one per video frame at
``k / fps`` until the recording's last phone ends::

    {"time_s": 0.04, "points_mm": {"corner_left": [x, y], ...}, "phoneme": "B", "final": true}

With ``-v``, each block's latency is logged on stderr: how far the final postures trail the
audio delivered so far (the recogniser's delay plus the look-ahead).  On GRID s1 ``bbal6n`` with
its ``--text``, they trail by 0.5-0.6 s during speech: the recogniser's final margin (0.3 s),
the look-ahead (0.15 s) and the phone in progress.

Exit status: 0; 2 for an unreadable recording, no speech or bad options (one line on stderr);
1 if the model fails.
"""
from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # runnable from a checkout
sys.path.insert(0, str(Path(__file__).resolve().parent))       # the shared stream helpers

from stream_stdin import add_stream_arguments, run_stream, stream_animator, write_final, write_rest  # noqa: E402
from synth.core.errors import InputError  # noqa: E402
from synth.output.audio import iter_audio  # noqa: E402

PROG = "stream_recording"
log = logging.getLogger(PROG)


def live_blocks(path: str | Path, *, block_s: float, rate_hz: int, fast: bool):
    """The recording's ``rate_hz`` mono blocks, each yielded once the wall clock reaches its end
    (at once with ``fast``), with the audio delivered so far (s).  The file is opened and
    checked at the call."""
    blocks = iter_audio(path, sample_rate_hz=rate_hz, mono=True, block_s=block_s)

    def paced():
        t0 = time.monotonic()
        delivered = 0
        for block in blocks:
            delivered += block.shape[0]
            wait = t0 + delivered / rate_hz - time.monotonic()
            if not fast and wait > 0:
                time.sleep(wait)
            yield block, delivered / rate_hz

    return paced()


def stream(path: str | Path, anim, writer, *, text: str | None, block_s: float, fast: bool) -> None:
    """Recognise ``path`` block by block into ``anim``, writing the final frames as they come."""
    from synth.speech.recognize import RECOGNITION_RATE_HZ, LiveRecognizer
    blocks = live_blocks(path, block_s=block_s, rate_hz=RECOGNITION_RATE_HZ, fast=fast)
    recognizer = LiveRecognizer(text=text)
    for block, heard_s in blocks:
        anim.append_phones(recognizer.feed(block))
        write_final(anim, writer)
        log.info("%.2f s heard, postures final to %.2f s", heard_s, max(anim.final_until_s, 0.0))
    anim.append_phones(recognizer.finish())
    write_rest(anim, writer)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("recording", help="the audio file to treat as live")
    parser.add_argument("--text", default=None, help="the words spoken (aligned live); default: recognise the phones")
    parser.add_argument("--fast", action="store_true", help="do not wait for the recording's pace")
    parser.add_argument("--block-ms", type=float, default=100.0, help="audio per block, ms (default 100)")
    add_stream_arguments(parser)
    args = parser.parse_args(argv)

    def body() -> None:
        if not 1.0 <= args.block_ms <= 10000.0:
            raise InputError(f"--block-ms {args.block_ms} is out of range; expected 1 to 10000 ms")
        anim, writer = stream_animator(args)
        stream(args.recording, anim, writer, text=args.text, block_s=args.block_ms / 1000.0, fast=args.fast)

    return run_stream(PROG, args, body)


if __name__ == "__main__":
    sys.exit(main())
