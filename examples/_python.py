"""Let the examples run as written, under any python3.

They need numpy (and mpi4py for the in-situ one) from Debian's packages, which a pyenv or venv
`python3` first on PATH lacks: then they re-run themselves once under /usr/bin/python3. And they
find the module of the README's build (build/python) when it is not installed (pip install .).
"""
import importlib.util
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def ensure(modules=("numpy",)):
    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    system = "/usr/bin/python3"
    # (Not by comparing interpreters: a venv's python is Debian's binary without Debian's packages.)
    if missing and os.environ.get("SCRIM_EXAMPLE_REEXEC") != "1" and os.path.exists(system):
        os.environ["SCRIM_EXAMPLE_REEXEC"] = "1"
        os.execv(system, [system, *sys.argv])
    if missing:
        sys.exit(f"{os.path.basename(sys.argv[0])}: missing Python packages {', '.join(missing)}; "
                 "apt-get install python3-numpy python3-mpi4py (scripts/setup does), or pip install numpy mpi4py")
    if importlib.util.find_spec("scrim") is None:
        sys.path.insert(0, os.path.join(ROOT, "build", "python"))
        if importlib.util.find_spec("scrim") is None:
            sys.exit(f"{os.path.basename(sys.argv[0])}: no scrim module: build it (scripts/setup, into build/python) "
                     "or pip install .")
