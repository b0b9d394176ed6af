"""The command-line entry points live in :mod:`synth.cli`; this top-level ``cli.py`` is a shim.

It keeps ``python cli.py ...`` and ``import cli`` working from a checkout.  The console
scripts point at ``synth.cli`` so that no top-level module called ``cli`` is installed
into site-packages, where it could clash with another package's.
"""
import sys

from synth import cli as _cli

if __name__ == "__main__":
    _cli.main()
else:
    # ``import cli`` is synth.cli itself, so monkeypatching either name patches both
    sys.modules[__name__] = _cli
