"""Run the kit's Python entry points under an interpreter that has its packages.

The kit uses Debian's python3 packages (numpy, scipy, pandas, matplotlib, statsmodels) and
pingouin from PyPI.  When the `python3` first on PATH lacks them (a pyenv or venv interpreter,
say) the entry scripts re-run themselves under /usr/bin/python3, once.
"""
import importlib.util
import os
import sys


def ensure(modules=("numpy", "scipy")):
    missing = [m for m in modules if importlib.util.find_spec(m) is None]
    if not missing:
        return
    system = "/usr/bin/python3"
    if os.environ.get("SCRIM_STUDY_REEXEC") != "1" and os.path.exists(system) and \
            os.path.realpath(sys.executable) != os.path.realpath(system):
        os.environ["SCRIM_STUDY_REEXEC"] = "1"
        os.execv(system, [system, *sys.argv])
    sys.exit(f"{os.path.basename(sys.argv[0])}: missing Python packages {', '.join(missing)}; run "
             "apt-get install python3-numpy python3-scipy python3-pandas python3-matplotlib python3-statsmodels "
             "python3-seaborn python3-sklearn python3-tabulate python3-xarray python3-pil and "
             "pip install --break-system-packages --no-deps pingouin==0.5.5 pandas-flavor==0.8.1")
