"""Command-line entry points: ``say``, ``say-align``, ``say-fit``, ``say-plot`` and ``say-stimuli``.

Thin by design: parse the arguments, make one library call, report, and exit with a meaningful code
(0 success, 2 bad input or unwritable output, 130 interrupted), every command through :func:`_run`;
``*_main(argv)`` returns the code (for tests).  The progress bar is drawn here only (library: a callback).
"""
from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Callable
from pathlib import Path

EXIT_OK, EXIT_USAGE, EXIT_INTERRUPTED = 0, 2, 130


def _run(parser: argparse.ArgumentParser, work: Callable[[argparse.Namespace, argparse.ArgumentParser], int],
         argv: list[str] | None, *, interrupted: str = "interrupted") -> int:
    """One command: parse ``argv``, set up logging (INFO with ``-v``), run ``work(args, parser)``.

    A library error (:class:`synth.core.errors.SynthError`) or a Ctrl-C becomes one line on
    stderr (``PROG: error: ...``, or ``PROG: <interrupted>``) and exit code 2 or 130; a usage
    error exits with 2 through ``parser.error``.
    """
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO if getattr(args, "verbose", False) else logging.WARNING,
                        format="%(name)s: %(message)s")
    from synth.core.errors import SynthError
    try:
        return work(args, parser)
    except KeyboardInterrupt:
        print(f"{parser.prog}: {interrupted}", file=sys.stderr)
        return EXIT_INTERRUPTED
    except SynthError as exc:
        print(f"{parser.prog}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (``say: error: ...``) and exit code 2; the aligner's thresholds
    (``<min_voiced_s>``) are filled into --help only, so that a run does not load the aligner."""

    def error(self, message: str):  # noqa: D102
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")

    def format_help(self) -> str:  # noqa: D102
        from synth.speech.recognize import AlignmentSettings as limits
        text = super().format_help().replace("<min_voiced_s>", f"{limits.min_voiced_s:g}")
        return text.replace("<max_phone_s>", f"{limits.max_phone_s:g}")


def _ranged(kind, lo, hi, what):
    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} {text!r} is not a number") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{what} {text!r} is out of range; expected {lo} to {hi}")
        return value
    return parse


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size {text!r} is not WIDTHxHEIGHT (e.g. 640x480)") from None
    if not (16 <= w <= 7680 and 16 <= h <= 4320) or w % 2 or h % 2:
        raise argparse.ArgumentTypeError(f"size {text!r}: expected even width and height up to 7680x4320, "
                                         "and at least 1/8 of the face image (40x48 for the default face)")
    return w, h


class _ProgressBar:
    """A one-line progress bar on stderr (only when stderr is a terminal).

    Kept rather than tqdm: no dependency and no import on ``say``'s start, measured in docs/cli.md.
    """

    def __init__(self, enabled: bool, label: str = "rendering", unit: str = "frames"):
        self.enabled = enabled and sys.stderr.isatty()
        self.last = -1
        self.label, self.unit = label, unit

    def __call__(self, done: int, total: int | None) -> None:
        if not self.enabled or not total:
            return
        pct = int(100 * done / total)
        if pct != self.last:
            self.last = pct
            bar = "#" * (pct // 4)
            sys.stderr.write(f"\r{self.label} [{bar:<25}] {pct:3d}% ({done}/{total} {self.unit})")
            if done >= total:
                sys.stderr.write("\n")
            sys.stderr.flush()


def say_parser() -> argparse.ArgumentParser:
    """The ``say`` command line: what to say, the outputs, external timing, speech, face and model."""
    p = _Parser(
        prog="say",
        description="Write a video of a face speaking TEXT: espeak-ng speech drives a 2-D mass-spring "
                    "muscle model of the mouth (Waters & Frisbie 1995), texture-mapped onto a portrait.  "
                    "With --audio REC the face lip-syncs a recording instead: TEXT (or -f FILE) is aligned "
                    "to it, or with no text its phones are recognised (rougher); the video carries the "
                    "recording and lasts as long as it.",
        epilog="Outputs are written atomically: an existing file is replaced only when the new one is "
               "complete, and nothing is left behind on an error or Ctrl-C.  Exit codes: 0 ok, "
               "2 bad input, 130 interrupted.",
    )
    _add_source_arguments(p)
    _add_recording_arguments(p)
    out = _add_output_arguments(p)
    _add_timing_arguments(p)
    _add_export_arguments(out)
    _add_speech_arguments(p)
    _add_model_arguments(p)
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("-v", "--verbose", action="store_true", help="log what each stage does")
    return p


def _add_source_arguments(p: argparse.ArgumentParser) -> None:
    """TEXT, -f FILE or --phonemes."""
    src = p.add_argument_group("what to say (one of)")
    src.add_argument("text", nargs="?", help="the words to speak, e.g. \"what's up doc\"")
    src.add_argument("-f", "--file", metavar="FILE", help="read the text from FILE ('-' for stdin)")
    src.add_argument("--phonemes", metavar="ARPABET",
                     help="speak an ARPAbet string: one space between phonemes, two between words, "
                          "stress digits optional, e.g. \"W AH1 T S  AH1 P  D AA1 K\"")


def _add_recording_arguments(p: argparse.ArgumentParser) -> None:
    """--audio REC (lip-sync a recording, or the audio of --timing) and --allow-partial."""
    rec = p.add_argument_group("a recording (instead of espeak-ng)")
    rec.add_argument("--audio", metavar="REC",
                     help="lip-sync this recording (WAV, FLAC, MP3, M4A, Ogg, ...; any rate and channels): TEXT "
                          "or -f FILE is aligned to it (PocketSphinx, the project's pronunciations), no text: its "
                          "phones are recognised.  The video carries REC (its channels, its rate where AAC allows "
                          "it) and lasts as long as it; the output is named after TEXT, else after REC.  It fails "
                          "(exit 2, nothing written) on less than <min_voiced_s> s of speech, or a text "
                          "that does not fit (a chunk that does not align, most words with a phone over "
                          "<max_phone_s> s).  With --timing: the audio to mux, the timing from the file")
    rec.add_argument("--allow-partial", action="store_true",
                     help="with --audio REC and text: spread the words of the stretches that fail to align over "
                          "their time, with a warning naming them (default: an error)")


def _add_output_arguments(p: argparse.ArgumentParser) -> argparse._ArgumentGroup:
    """The video, its format and the files written beside it; the group (the exports join it)."""
    out = p.add_argument_group("output")
    out.add_argument("-o", "--output", metavar="OUT",
                     help="video file (.mp4, .mov, .mkv) or .wav for the audio alone; default: named after "
                          "the text, e.g. whats_up_doc.mp4, in the current folder")
    out.add_argument("--fps", type=_ranged(float, 1, 240, "fps"), default=30.0,
                     help="video frame rate, 1-240 (default 30)")
    out.add_argument("--size", type=_size, metavar="WxH",
                     help="scale the output to WxH pixels (even); default: the face image's size, rounded to even")
    out.add_argument("--quality", default="default",
                     help="x264 encoding: draft (ultrafast, CRF 28), default (veryfast, CRF 20), high (slow, "
                          "CRF 17), or PRESET:CRF")
    out.add_argument("--no-audio", action="store_true", help="video only (timing still from the TTS, timing file or recording)")
    out.add_argument("--wav", metavar="FILE", help="also write the speech audio as a WAV file")
    out.add_argument("--frames", metavar="DIR",
                     help="also write every frame as DIR/frame_NNNNNN.png; DIR must be new or empty (see --force)")
    out.add_argument("--force", action="store_true",
                     help="let --frames DIR replace a folder that is not empty, as a whole")
    out.add_argument("--track", metavar="FILE",
                     help="also write the posture track, one row per video frame (.csv or .json; see README's posture track)")
    return out


def _add_timing_arguments(p: argparse.ArgumentParser) -> None:
    """A timing file (and audio) instead of espeak-ng."""
    imp = p.add_argument_group("external timing (instead of espeak-ng)")
    imp.add_argument("--timing", metavar="FILE",
                     help="drive the mouth from a phone timing file: Praat TextGrid, MBROLA .pho, HTK/ESPS .lab "
                          "(also HTS full-context), Amazon Polly speech marks, Rhubarb Lip Sync TSV/JSON, or our "
                          "JSON timeline; TEXT is then optional and only names the output")
    imp.add_argument("--timing-format", choices=("textgrid", "pho", "lab", "polly", "rhubarb", "json"),
                     help="the timing file's format (default: detected from extension and content)")
    imp.add_argument("--tier", metavar="NAME", help="TextGrid tier holding the phones (default: 'phones')")
    imp.add_argument("--alphabet", choices=("arpabet", "ipa", "sampa", "espeak"),
                     help="the labels' alphabet (default: the format's own: ARPAbet for TextGrid, .lab and JSON; "
                          "SAMPA for .pho)")
    imp.add_argument("--export-timeline", metavar="FILE.json",
                     help="also write the phoneme timeline as JSON (readable again with --timing)")


def _add_export_arguments(out: argparse._ArgumentGroup) -> None:
    """Mouth cues and viseme weights (in the output group, after the timing options in the usage line)."""
    out.add_argument("--export-cues", metavar="FILE",
                     help="also write Rhubarb Lip Sync mouth cues read from the lips' geometry "
                          "(.tsv, .json, .xml, or .dat Moho/OpenToonz switch data; see docs/exports.md)")
    out.add_argument("--dat-preston-blair", action="store_true",
                     help="with --export-cues FILE.dat: Preston Blair shape names (MBP, etc, E, AI, ...; OpenToonz)")
    out.add_argument("--export-visemes", metavar="FILE.csv",
                     help="also write MPEG-4/Oculus viseme weights per frame (sil, PP, ..., ou; rows sum to 1)")


def _add_speech_arguments(p: argparse.ArgumentParser) -> None:
    """espeak-ng's voice and rate."""
    from synth.speech import espeak

    voice = p.add_argument_group("speech")
    # default None, so that giving them with a recording (where they mean nothing) is seen
    voice.add_argument("--voice",
                       help="espeak-ng voice (default en-us, which matches the ARPAbet lexicon)")
    voice.add_argument("--rate", type=_ranged(float, espeak.RATE_MIN_WPM, espeak.RATE_MAX_WPM, "rate"),
                       metavar="WPM",
                       help=f"speaking rate in words per minute, {espeak.RATE_MIN_WPM}-{espeak.RATE_MAX_WPM} "
                            f"(default {espeak.RATE_NORMAL_WPM})")


def _add_model_arguments(p: argparse.ArgumentParser) -> None:
    """The face, the integrator, the model's segments, the viseme table, coarticulation and expression."""
    face = p.add_argument_group("face and model")
    face.add_argument("--face", metavar="IMAGE", help="a frontal portrait to animate (default: Grace Hopper)")
    face.add_argument("--face-points", metavar="YAML",
                      help="the portrait's seven points in pixels: corner_left, corner_right, upper_outer, "
                           "lower_outer, upper_inner, lower_inner, chin (required with --face)")
    face.add_argument("--integrator", choices=("implicit", "euler"), default="implicit",
                      help="implicit: L-stable Rosenbrock (default); euler: the paper's forward Euler")
    face.add_argument("--segments", type=_ranged(int, 2, 64, "segments"),
                      help="orbicularis oris segments per band (even; default from the model file)")
    face.add_argument("--visemes", metavar="YAML", help="a viseme table to use instead of visemes/visemes.yaml (fitted to GRID s1); visemes/hand_set.yaml is the hand-set table")
    face.add_argument("--coarticulation", choices=("inertia", "dominance", "keyframe"), default="dominance",
                      help="dominance: Cohen-Massaro blending of the targets, P B M F V owning the lips until "
                           "released, the blend driving the dynamics (default, chosen by bench/fidelity.py); "
                           "inertia: each phoneme's vector switched on shortly before its onset, the dynamics "
                           "do the rest; keyframe: postures interpolated between phoneme midpoints without "
                           "dynamics (the paper's parametric baseline)")
    from synth.articulation.expressions import EXPRESSIONS
    listing = "; ".join(f"{n}: " + ", ".join(f"{m} {v:g}" for m, v in c.items()) for n, c in EXPRESSIONS.items())
    face.add_argument("--expression", metavar="NAME=W,...", default="",
                      help="add expressions to the speech, weights 0-1 summing to at most 1, e.g. smile=0.4,frown=0.2; "
                           "the bilabials press harder to close through them; they sum with "
                           f"the speech controls through the same muscle forces.  Expressions: {listing}")


def _read_text(args, parser) -> tuple[str | None, str | None]:
    if args.timing is None:
        lone = [flag for flag, value in (("--timing-format", args.timing_format), ("--tier", args.tier),
                                         ("--alphabet", args.alphabet)) if value is not None]
        if lone:
            parser.error(f"{', '.join(lone)} describe{'s' if len(lone) == 1 else ''} a timing file; "
                         "give it with --timing FILE")
    if args.allow_partial and (args.audio is None or args.timing is not None):
        parser.error("--allow-partial goes with --audio REC without --timing (it is about aligning a recording)")
    if args.timing is not None:
        if args.file is not None or args.phonemes is not None:
            parser.error("--timing takes the phones from the timing file; do not also give -f or --phonemes")
        return args.text, None
    if args.audio is not None:
        for flag, value, why in (("--phonemes", args.phonemes, "the phones come from the recording (give its "
                                  "words as TEXT or -f FILE, or nothing to recognise them)"),
                                 ("--rate", args.rate, "the timing is the recording's"),
                                 ("--voice", args.voice, "the voice is the recording's")):
            if value is not None:
                parser.error(f"{flag} is for espeak-ng's speech; with --audio REC {why}")
        if args.text is not None and args.file is not None:
            parser.error("give TEXT or -f FILE (the recording's words), not both")
        return (_file_text(args.file, parser) if args.file is not None else args.text), None
    if sum(x is not None for x in (args.text, args.file, args.phonemes)) != 1:
        parser.error("give exactly one of TEXT, -f FILE or --phonemes (or --audio REC, or --timing FILE)")
    return (_file_text(args.file, parser), None) if args.file is not None else (args.text, args.phonemes)


def _file_text(name: str, parser) -> str:
    """The text of ``-f FILE`` ('-': stdin)."""
    try:
        return sys.stdin.read() if name == "-" else Path(name).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        parser.error(f"cannot read text file {name!r}: {getattr(exc, 'strerror', None) or exc}")


def say_main(argv: list[str] | None = None) -> int:
    """``say``: text, ARPAbet or a timing file to a video (and the outputs asked for); the exit code."""
    return _run(say_parser(), _say, argv, interrupted="interrupted; nothing was written")


def _say(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    text, phonemes = _read_text(args, parser)
    if (args.face is None) != (args.face_points is None):
        parser.error("--face and --face-points go together")
    if args.force and args.frames is None:
        parser.error("--force goes with --frames DIR (it lets DIR replace a folder that is not empty)")
    if args.segments is not None and args.segments % 2:
        parser.error(f"segments {args.segments} must be even")

    from synth.core.errors import SynthError
    from synth.articulation.expressions import parse_expression
    from synth.pipeline import Options, default_output_name, say, say_recording, say_timing
    from synth.speech import espeak

    try:
        expression = parse_expression(args.expression)
    except SynthError as exc:
        parser.error(str(exc))

    output = args.output
    if output is None and args.file not in (None, "-"):
        output = Path(args.file).stem + ".mp4"
    rate_wpm = float(espeak.RATE_NORMAL_WPM) if args.rate is None else args.rate
    options = Options(
        voice=args.voice or "en-us", rate_wpm=rate_wpm, fps=args.fps, size=args.size, quality=args.quality,
        face_image=args.face, face_points=args.face_points, audio=not args.no_audio, wav=args.wav,
        frames_dir=args.frames, track=args.track, integrator=args.integrator, segments=args.segments,
        visemes=args.visemes, export_timeline=args.export_timeline, export_cues=args.export_cues,
        export_visemes=args.export_visemes, dat_preston_blair=args.dat_preston_blair, force=args.force,
        coarticulation=args.coarticulation, expression=expression)
    progress = _ProgressBar(not args.quiet)
    if args.timing is not None:
        result = say_timing(args.timing, text=text, output=output, fmt=args.timing_format,
                            alphabet=args.alphabet, tier=args.tier, audio_path=args.audio,
                            options=options, progress=progress)
    elif args.audio is not None:
        result = say_recording(args.audio, text=text, output=output, allow_partial=args.allow_partial,
                               options=options, progress=progress,
                               align_progress=_ProgressBar(not args.quiet, "aligning", "ms of audio"))
    else:
        result = say(text, phonemes=phonemes, output=output or default_output_name(text, phonemes),
                     options=options, progress=progress)
    print(result.output)
    return EXIT_OK


def align_parser() -> argparse.ArgumentParser:
    """The ``say-align`` command line: a recording, its words, the alignment file."""
    p = _Parser(
        prog="say-align",
        description="Align the words of a recording to it (PocketSphinx's stock US English model, the project's "
                    "pronunciations) and write the alignment for other tools, without animating.  OUT by "
                    "extension: .TextGrid (Praat: a 'words' and a 'phones' tier), .lab (one 'start end PHONE' line "
                    "per phone, seconds, ARPAbet with stress, sil for silence) or .json (this project's timeline).  "
                    "'say --timing OUT --audio REC' animates it.",
        epilog="Less than <min_voiced_s> s of speech, or a text that does not fit (most words with a phone over "
               "<max_phone_s> s, or a chunk that does not align), is an error: one line, nothing written.  Exit "
               "codes: 0 ok, 2 bad input or no alignment, 130 interrupted.",
    )
    p.add_argument("recording", metavar="REC", help="the recording (WAV, FLAC, MP3, M4A, Ogg, ...; any rate)")
    p.add_argument("text", nargs="?", metavar="TEXT", help="its words")
    p.add_argument("-f", "--file", metavar="FILE", help="read the words from FILE ('-' for stdin)")
    p.add_argument("-o", "--output", metavar="OUT", required=True, help="the alignment: .TextGrid, .lab or .json")
    p.add_argument("--allow-partial", action="store_true", help="as say --allow-partial")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("-v", "--verbose", action="store_true", help="log what each stage does")
    return p


def align_main(argv: list[str] | None = None) -> int:
    """``say-align``: a recording and its words to an alignment file; the exit code."""
    return _run(align_parser(), _align, argv, interrupted="interrupted; nothing was written")


def _align(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    if (args.text is None) == (args.file is None):
        parser.error("give the recording's words: exactly one of TEXT or -f FILE")
    text = _file_text(args.file, parser) if args.file is not None else args.text
    from synth.pipeline import align_to_file
    print(align_to_file(args.recording, args.output, text=text, allow_partial=args.allow_partial,
                        progress=_ProgressBar(not args.quiet, "aligning", "ms of audio")))
    return EXIT_OK


def fit_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="say-fit", description="Fit the muscle model to lip tracks (Waters & Frisbie 1995, 5.3): "
                "per-frame input vectors of one track, the viseme table of GRID s1, or GRID phone alignments.")
    p.add_argument("track", nargs="?", help="lip track CSV (GRID pixel or musclemouth mm track)")
    p.add_argument("--align", help="word (.align) or phone (.lab) alignment for the rest frames "
                   "(default: a sibling .align if present)")
    p.add_argument("--mode", choices=("static", "dynamic"), default="static",
                   help="static: equilibrium postures; dynamic: one vector per frame through the dynamics")
    p.add_argument("--raw", action="store_true", help="fit absolute points (default: subtract the face's "
                   "fixed asymmetry, synth.fitting.fit.rest_offset_mm)")
    p.add_argument("-o", "--output", help="per-frame fit CSV to write (with TRACK)")
    p.add_argument("--build-visemes", metavar="GRID_DIR", help="fit the viseme table to GRID s1's fitting set")
    p.add_argument("--refine-visemes", metavar="TABLE",
                   help="refine a built viseme table in control space through the model over the fitting set "
                   "(one damped Gauss-Newton step, held to the built vectors; --out: where to write it; the "
                   "packaged table was built, then refined so; see docs/fitting.md)")
    p.add_argument("--grid", help="--refine-visemes: GRID s1 folder (default: shared/data/grid_s1 beside the repo)")
    p.add_argument("--write-alignments", metavar="GRID_DIR", help="write <id>.lab phone alignments of GRID")
    p.add_argument("--identify-dynamics", metavar="GRID_DIR",
                   help="identify the model's dynamics (mass, damping, activation rise and fall, jaw) on GRID "
                   "s1's fitting set, the visemes held fixed; --out: the muscle-model YAML whose dynamics "
                   "section to write (see docs/fitting.md)")
    p.add_argument("--search-size", type=_ranged(int, 1, 200, "search-size"), default=24,
                   help="--identify-dynamics: fitting utterances the search runs on (default 24)")
    p.add_argument("--max-evals", type=_ranged(int, 1, 1000, "max-evals"), default=40,
                   help="--identify-dynamics: objective evaluations of the search (default 40)")
    p.add_argument("--objective", choices=("lips", "measures"), default="lips",
                   help="--identify-dynamics: lips (default) = outer aperture and lower lip; measures = the four "
                   "fidelity measures (width and inner aperture too) plus a closure term for P, B, M")
    p.add_argument("--method", choices=("hmm", "dtw", "proportional"), default="hmm",
                   help="--write-alignments: hmm (default) = the speaker's phone HMMs, trained on the fitting "
                   "set from the dtw alignments; dtw = espeak-ng's rendition warped onto each word; "
                   "proportional = words split by espeak-ng's durations")
    p.add_argument("--out", help="output folder (--build-visemes: visemes/; --write-alignments: the .lab folder)")
    p.add_argument("--phones", help="--build-visemes, --refine-visemes: folder of <id>.lab alignments "
                   "(default data/grid_s1/phones)")
    p.add_argument("--acoustic-timing", action="store_true",
                   help="--build-visemes: no articulatory timing (boundary shifts): keys on the alignments' "
                   "boundaries as they are")
    p.add_argument("--workers", type=_ranged(int, 1, 64, "workers"), default=2, help="processes (default 2)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("-v", "--verbose", action="store_true", help="log progress messages")
    return p


def fit_main(argv: list[str] | None = None) -> int:
    """``say-fit``: fit one track, build or refine the viseme table, or align GRID; the exit code."""
    command = "say-fit " + " ".join(sys.argv[1:] if argv is None else argv)
    return _run(fit_parser(), lambda args, parser: _fit(args, parser, command=command), argv)


def _fit(args: argparse.Namespace, parser: argparse.ArgumentParser, *, command: str) -> int:
    modes = [m for m in (args.track, args.build_visemes, args.refine_visemes, args.write_alignments,
                         args.identify_dynamics) if m is not None]
    if len(modes) != 1:
        parser.error("give exactly one of TRACK, --build-visemes GRID_DIR, --refine-visemes TABLE, "
                     "--write-alignments GRID_DIR, --identify-dynamics GRID_DIR")
    if args.track is not None and args.output is None:
        parser.error("TRACK needs -o OUT.csv")
    if args.track is None and args.out is None:
        parser.error("--build-visemes, --refine-visemes, --write-alignments and --identify-dynamics need --out")

    if args.build_visemes is not None:
        import time
        from synth.fitting.build import build_visemes
        t0 = time.perf_counter()
        doc = build_visemes(args.build_visemes, args.out, phones_dir=args.phones, workers=args.workers,
                            command=command, boundary_shifts=not args.acoustic_timing,
                            progress=_ProgressBar(not args.quiet, "fitting", "steps"))
        fitted = sum(1 for e in doc["visemes"].values() if str(e.get("source", "")).startswith("fitted"))
        print(f"{Path(args.out) / 'visemes.yaml' if Path(args.out).is_dir() else args.out}: "
              f"{fitted} phonemes fitted in {time.perf_counter() - t0:.0f} s")
    elif args.refine_visemes is not None:
        import time
        from synth.fitting.grid import DEFAULT_GRID_DIR
        from synth.fitting.refine import refine_visemes
        t0 = time.perf_counter()
        doc = refine_visemes(args.grid or DEFAULT_GRID_DIR, args.refine_visemes, args.out, phones_dir=args.phones,
                             workers=args.workers, command=command,
                             progress=_ProgressBar(not args.quiet, "refining", "utterances"))
        print(f"{Path(args.out) / 'visemes.yaml' if Path(args.out).is_dir() else args.out}: "
              f"{doc['generated_by'].count('--refine-visemes')} control-space step(s), this one in "
              f"{time.perf_counter() - t0:.0f} s")
    elif args.identify_dynamics is not None:
        from synth.fitting.identify import identify_to_file
        result = identify_to_file(args.identify_dynamics, args.out, phones_dir=args.phones, workers=args.workers,
                                  search_size=args.search_size, max_evals=args.max_evals, command=command,
                                  objective=args.objective)
        print(f"{args.out}: dynamics identified; {result.report()}")
    elif args.write_alignments is not None:
        from synth.fitting.grid import write_grid_alignments
        from synth.fitting.split import grid_ids, split_ids
        train = split_ids(grid_ids(args.write_alignments)).fitting if args.method == "hmm" else None
        paths = write_grid_alignments(args.write_alignments, args.out, method=args.method, train_ids=train,
                                      workers=args.workers,
                                      progress=_ProgressBar(not args.quiet, "aligning", "steps"))
        print(f"{args.out}: {len(paths)} alignments")
    else:
        from synth.fitting.dynamic import fit_dynamic
        from synth.fitting.fit import network_for_track, rest_offset_mm, write_fit_csv
        from synth.fitting.static import fit_static
        from synth.fitting.tracks import read_track
        track = read_track(args.track, align=args.align)
        net = network_for_track(track.rest_mm)
        target = track.points_mm if args.raw else track.points_mm - rest_offset_mm(net, track.rest_mm)
        bar = _ProgressBar(not args.quiet, "fitting", "frames")
        if args.mode == "static":
            result = fit_static(net, target, valid=track.valid, progress=bar)
        else:
            result = fit_dynamic(net, target, fps=track.fps, valid=track.valid, progress=bar)
        write_fit_csv(args.output, result, track.times_s, net.controls.names)
        print(f"{args.output}: {int(result.fitted.sum())} frames, mean residual {result.mean_residual_mm:.3f} mm "
              f"({100 * result.mean_residual_mm / net.spec.rest_width_mm:.2f} % of the mouth width)")
    return EXIT_OK


def plot_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="say-plot", description="Figures 3-5 and Table 3 of Waters & Frisbie (1995) from GRID s1.")
    p.add_argument("--grid", help="GRID s1 folder (default: shared/data/grid_s1 next to the repository)")
    p.add_argument("--out", default="docs", help="output folder for the PNGs (default docs/)")
    p.add_argument("--utterance", help="held-out utterance id to plot (default: the first held-out)")
    p.add_argument("--visemes", help="viseme YAML (default: the packaged table)")
    p.add_argument("-v", "--verbose", action="store_true", help="log progress messages")
    return p


def plot_main(argv: list[str] | None = None) -> int:
    """``say-plot``: the paper's figures from GRID s1; the exit code."""
    return _run(plot_parser(), _plot, argv)


def _plot(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    from synth.fitting.plots import make_figures
    paths = make_figures(args.grid, args.out, uid=args.utterance, viseme_path=args.visemes)
    for path in paths:
        print(path)
    return EXIT_OK


def stimuli_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="say-stimuli",
                description="Prepare an audiovisual speech-intelligibility experiment from one YAML spec: one MP4 "
                            "(and WAV) per stimulus, manifest.csv/.json and per-participant trial lists.  "
                            "'say-stimuli merge DIR' joins the manifests of --shard runs.  The spec's schema is in "
                            "README; see examples/mcgurk.yaml and examples/sentences_in_noise.yaml.",
                epilog="Every file is written atomically and the manifest after every stimulus, so a killed run "
                       "resumes where it stopped; a changed spec regenerates exactly the stimuli whose "
                       "parameters changed.  Exit codes: 0 ok, 2 bad spec, 130 interrupted.")
    p.add_argument("spec", help="experiment YAML, or 'merge' followed by the output folder")
    p.add_argument("folder", nargs="?", help="with 'merge': the output folder whose shards to join")
    p.add_argument("-o", "--output", metavar="DIR", help="output folder (created if needed)")
    p.add_argument("--jobs", type=_ranged(int, 1, 64, "jobs"), default=1, help="worker processes (default 1)")
    p.add_argument("--shard", metavar="K/N", help="run only shard K of N of a deterministic partition")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    return p


class _EtaBar(_ProgressBar):
    """The progress bar with an estimate of the time left."""

    def __init__(self, enabled: bool):
        super().__init__(enabled, "stimuli", "stimuli")
        import time
        self._clock = time.monotonic
        self._t0 = None

    def __call__(self, done: int, total: int | None) -> None:
        if self._t0 is None:
            self._t0 = self._clock()
        if self.enabled and total and done:
            left = (self._clock() - self._t0) / done * (total - done)
            self.unit = f"stimuli, ETA {int(left // 60)}:{int(left % 60):02d}"
            self.last = -1
        super().__call__(done, total)


def stimuli_main(argv: list[str] | None = None) -> int:
    """``say-stimuli``: a spec's stimuli, or ``merge`` of a sharded run's manifests; the exit code."""
    return _run(stimuli_parser(), _stimuli, argv,
                interrupted="interrupted; finished stimuli are kept, rerun to continue")


def _stimuli(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    import signal

    from synth.stimuli.manifest import merge
    from synth.stimuli.runner import run

    # SIGTERM (a batch scheduler's kill) shuts the pool down like Ctrl-C
    signal.signal(signal.SIGTERM, lambda *_: (_ for _ in ()).throw(KeyboardInterrupt()))
    if args.spec == "merge":
        if not args.folder:
            parser.error("merge needs the output folder: say-stimuli merge DIR")
        print(f"merged manifest: {merge(args.folder)}")
        return EXIT_OK
    if not args.output:
        parser.error("give the output folder with -o DIR")
    rep = run(args.spec, args.output, jobs=args.jobs, shard=args.shard, progress=_EtaBar(not args.quiet))
    print(f"{rep.generated} stimuli made, {rep.reused} already done, {rep.removed} no longer in the spec removed"
          + (f", {rep.scaled} scaled down to avoid clipping" if rep.scaled else ""))
    print(f"manifest: {rep.manifest}" + ("" if rep.complete else
          f"  (shard {args.shard}: run `say-stimuli merge {args.output}` when all shards are done)"))
    return EXIT_OK


# ---- the console scripts (pyproject.toml) --------------------------------------------------
def main() -> None:
    """The ``say`` console script."""
    sys.exit(say_main())


def main_align() -> None:
    """The ``say-align`` console script."""
    sys.exit(align_main())


def main_fit() -> None:
    """The ``say-fit`` console script."""
    sys.exit(fit_main())


def main_plot() -> None:
    """The ``say-plot`` console script."""
    sys.exit(plot_main())


def main_stimuli() -> None:
    """The ``say-stimuli`` console script."""
    sys.exit(stimuli_main())


if __name__ == "__main__":
    main()
