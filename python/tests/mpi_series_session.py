"""Run under mpirun (2 ranks): a distributed scrim.Session on a time series, after set_time, then
changes that re-read each rank's brick (dsrb sets a rank aside; shading widens the ghost margin),
still renders the step it was set to: what a fresh distributed scrim.render of that step gives,
to 1e-5. Argument: a folder with the series s.series (written by the test). Exits non-zero on a
mismatch."""
import sys

import numpy as np
from mpi4py import MPI

import scrim

comm = MPI.COMM_WORLD
series = f"{sys.argv[1]}/s.series"
base = dict(size=(40, 32), exact=True)
failures = []
with scrim.Session(series, comm=comm, **base) as session:
    session.set_time(0.5)
    options = dict(base)
    for change in (dict(compositor="dsrb"), dict(shade=True), dict(compositor="radix-k")):
        session.set(**change)
        options.update(change)
        got = session.render()
        want = scrim.render(series, time=0.5, comm=comm, **options)
        if comm.Get_rank() == 0 and not np.allclose(got, want, atol=1e-5, rtol=0):
            failures.append(f"after {change}: differs by {np.abs(got - want).max()}")
if comm.Get_rank() == 0:
    print("\n".join(failures) if failures else f"{comm.Get_size()} ranks, series session: ok")
sys.exit(1 if failures else 0)
