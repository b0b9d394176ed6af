"""A long recording through `say --audio`: peak memory and time per minute of audio, short and long.

    python bench/long_recording.py [--short 60] [--long 240] [--repeat 1] [--size 160x192] [--fps 25] [--no-text]
                                   [--driver cli|library]

There is no long recording in the data, so one is built: the 240 GRID s1 utterances
(../shared/data/grid_s1/audio, in id order) concatenated into one 16 kHz mono WAV, 12 minutes,
with their transcripts (index.csv) as the text; ``--repeat 5`` repeats the whole set five times,
an hour.  The short length is the first ``--short`` utterances (60: 3 minutes).  Both files are
built in a temporary folder, never in the repository, and deleted afterwards.

For each length one fresh child process runs the command line, ``say --audio REC -f TEXT -o
OUT.mp4`` (``--no-text``: ``say --audio REC``, phone recognition; ``--driver library``: the
library call behind it, :func:`synth.pipeline.say_recording`), so the figures include what a user pays: the interpreter and imports, decoding, alignment, the model, rendering and encoding
with the recording muxed.  Printed per length: the audio's minutes, peak memory (``ru_maxrss``
of the child, from ``os.wait4``), and wall and CPU time (user + system of the child, all threads)
per minute of audio; then the long / short ratios (flat memory: peak ratio near 1; linear time:
time-per-minute ratio near 1).  The load average before and after each run is printed: the
figures are only as good as the machine is quiet.
"""
from __future__ import annotations

import argparse
import csv
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import soundfile as sf

REPO = Path(__file__).resolve().parents[1]
GRID = REPO.parent / "shared" / "data" / "grid_s1"
#: The rate of GRID s1's audio (Hz), kept in the concatenation.
RATE_HZ = 16000


def utterances() -> list[tuple[str, str]]:
    """(id, transcript) of every GRID s1 utterance, in id order (index.csv)."""
    with open(GRID / "index.csv", newline="") as fh:
        return sorted((row["id"], row["transcript"]) for row in csv.DictReader(fh))


def build(folder: Path, *, n_utterances: int, repeat: int) -> tuple[Path, Path, float]:
    """Write ``long.wav`` and ``long.txt`` in ``folder``: the first ``n_utterances`` of GRID s1
    concatenated, ``repeat`` times.  Returns (wav, text file, duration in s).

    One utterance is held at a time, so the builder's memory does not grow with the length.
    """
    items = utterances()[:n_utterances]
    wav, txt = folder / f"long_{n_utterances}x{repeat}.wav", folder / f"long_{n_utterances}x{repeat}.txt"
    n = 0
    with sf.SoundFile(str(wav), "w", samplerate=RATE_HZ, channels=1, subtype="PCM_16") as out, \
            open(txt, "w", encoding="utf-8") as text:
        for _ in range(repeat):
            for uid, words in items:
                audio, rate = sf.read(str(GRID / "audio" / f"{uid}.flac"), dtype="float32")
                if rate != RATE_HZ or audio.ndim != 1:
                    raise SystemExit(f"{uid}.flac is {rate} Hz with shape {audio.shape}; expected "
                                     f"{RATE_HZ} Hz mono like the rest of GRID s1")
                out.write(audio)
                text.write(words + "\n")
                n += audio.size
    return wav, txt, n / RATE_HZ


def say_command(wav: Path, txt: Path | None, *, out: Path, size: str, fps: float, driver: str) -> list[str]:
    """The child's command: ``say --audio`` itself (``cli``), or this file calling
    :func:`synth.pipeline.say_recording`, the library call behind it (``library``)."""
    if driver == "cli":
        cmd = [sys.executable, str(REPO / "cli.py"), "--audio", str(wav), "-o", str(out), "--size", size,
               "--fps", str(fps), "--quality", "draft", "-q"]
        return cmd + (["-f", str(txt)] if txt is not None else [])
    return [sys.executable, str(Path(__file__).resolve()), "--child", str(wav), str(txt or ""), str(out), size,
            str(fps)]


def child(wav: str, txt: str, out: str, size: str, fps: str) -> None:
    """The ``library`` driver, in the child: say --audio's library call with the same options."""
    sys.path.insert(0, str(REPO))
    from synth import pipeline
    w, h = (int(v) for v in size.split("x"))
    text = Path(txt).read_text(encoding="utf-8") if txt else None
    pipeline.say_recording(wav, text=text, output=out,
                           options=pipeline.Options(size=(w, h), fps=float(fps), quality="draft"))


def measure(cmd: list[str]) -> dict:
    """Run ``cmd`` in a child process; its wall and CPU s and peak memory (MiB)."""
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    code = os.waitstatus_to_exitcode(status)
    if code != 0:
        raise SystemExit(f"{' '.join(cmd)} failed with exit code {code}: {err.strip()}")
    return {"wall_s": wall, "cpu_s": usage.ru_utime + usage.ru_stime, "peak_mib": usage.ru_maxrss / 1024,
            "load": (load0, os.getloadavg()[0])}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--short", type=int, default=60, help="utterances in the short recording (default 60, 3 min)")
    ap.add_argument("--long", type=int, default=None, help="utterances in the long recording (default: all 240)")
    ap.add_argument("--repeat", type=int, default=1, help="the 240 utterances this many times (5: an hour)")
    ap.add_argument("--size", default="160x192", help="video WxH (default 160x192: the bench is about length)")
    ap.add_argument("--fps", type=float, default=25.0, help="video frame rate (default 25)")
    ap.add_argument("--no-text", action="store_true", help="phone recognition (no transcript)")
    ap.add_argument("--driver", choices=("cli", "library"), default="cli",
                    help="the child runs say --audio (cli, default) or pipeline.say_recording (library)")
    ap.add_argument("--child", nargs=5, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(*args.child)
        return
    n_all = len(utterances())
    n_long = n_all if args.long is None else args.long
    if not 1 <= args.short < n_long <= n_all or args.repeat < 1:
        ap.error(f"--short {args.short} / --long {n_long} / --repeat {args.repeat}: expected "
                 f"1 <= short < long <= {n_all}, repeat >= 1")
    folder = Path(tempfile.mkdtemp(prefix="long_recording_"))
    try:
        print(f"{'length':>10s} {'audio min':>9s} {'peak MiB':>9s} {'wall s/min':>10s} {'CPU s/min':>10s} "
              f"{'load before/after':>18s}", flush=True)
        rows = []
        for n, repeat in ((args.short, 1), (n_long, args.repeat)):
            wav, txt, duration_s = build(folder, n_utterances=n, repeat=repeat)
            r = measure(say_command(wav, None if args.no_text else txt, out=folder / "out.mp4", size=args.size,
                                    fps=args.fps, driver=args.driver))
            minutes = duration_s / 60.0
            rows.append((minutes, r))
            print(f"{f'{n}x{repeat}':>10s} {minutes:9.2f} {r['peak_mib']:9.0f} {r['wall_s'] / minutes:10.1f} "
                  f"{r['cpu_s'] / minutes:10.1f} {r['load'][0]:9.2f}/{r['load'][1]:.2f}", flush=True)
            wav.unlink()
            (folder / "out.mp4").unlink()
        (m0, a), (m1, b) = rows
        print(f"long / short ({m1:.1f} / {m0:.1f} min): peak x{b['peak_mib'] / a['peak_mib']:.2f}, "
              f"wall per minute x{(b['wall_s'] / m1) / (a['wall_s'] / m0):.2f}, "
              f"CPU per minute x{(b['cpu_s'] / m1) / (a['cpu_s'] / m0):.2f}")
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
