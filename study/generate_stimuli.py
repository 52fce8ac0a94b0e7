#!/usr/bin/env python3
"""Generate the depth-of-field study's stimuli: python3 study/generate_stimuli.py CONFIG [--out DIR]."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _python  # noqa: E402

_python.ensure(("numpy", "scipy", "PIL"))
from dofkit.generate import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
