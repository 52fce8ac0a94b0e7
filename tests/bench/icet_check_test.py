#!/usr/bin/python3
"""The IceT adapter is IceT at its best: on the same partial images, composite-bench's icet:direct
and icet:sequential-automatic give the bare icetCompositeImage loop's image bit for bit, and take
no more than 1.5× its time (+1 ms) — an extra full-image pass or a copy in the timed frame, the
fault this check was written for, cost 1.5–2× (bench/icet_check.py; the 10 % target is a benchmark).

    icet_check_test.py BUILD_DIR
"""
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main():
    build = sys.argv[1]
    env = dict(os.environ, OMP_NUM_THREADS="1", OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    with tempfile.TemporaryDirectory() as dump:
        # Rendered partial images of an odd size, with tight rects that differ from rank to rank.
        subprocess.run(["mpirun", "--oversubscribe", "-np", "2", os.path.join(build, "bin", "scrim"), "composite-bench",
                        "--size", "301x257", "--source", f"render:{ROOT}/data/headsq/quarter.nhdr", "--compositors",
                        "tod-tree", "--frames", "1", "--dump", dump], check=True, env=env, stdin=subprocess.DEVNULL,
                       stdout=subprocess.DEVNULL, timeout=120)
        r = subprocess.run([sys.executable, os.path.join(ROOT, "bench", "icet_check.py"), "--dump", dump, "--ranks", "2",
                            "--rounds", "3", "--frames", "8", "--background", "0.1,0.2,0.3,1", "--build", build,
                            "--max-ratio", "1.5", "--slack-ms", "1"], env=env, stdin=subprocess.DEVNULL, timeout=300)
        sys.exit(r.returncode)


if __name__ == "__main__":
    main()
