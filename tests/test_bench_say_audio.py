"""bench/say_audio_e2e.py starts (its imports, including bench/say_e2e's shared helpers, and its parser)."""
import subprocess
import sys
from pathlib import Path


def test_say_audio_e2e_help_runs():
    bench = Path(__file__).resolve().parents[1] / "bench" / "say_audio_e2e.py"
    out = subprocess.run([sys.executable, str(bench), "--help"], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and "--quick" in out.stdout, out.stderr
