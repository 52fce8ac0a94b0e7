"""Render a field computed in numpy — no files in between.

    python3 examples/render_numpy.py [OUT.png]

A simulation's scalar field (here an analytic one) becomes a scrim.Volume; scrim.render returns
an (H, W, 4) float32 premultiplied-RGBA array, here also written as a PNG with alpha (output=,
transparent=: the array then keeps its alpha, which tells what the volume covers)."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import _python  # noqa: E402  (numpy from Debian's python3; the module from build/python)

_python.ensure(("numpy",))
import numpy as np  # noqa: E402

import scrim  # noqa: E402

out = sys.argv[1] if len(sys.argv) > 1 else "field.png"
z, y, x = np.mgrid[-1:1:96j, -1:1:96j, -1:1:128j]
# Two interfering spherical waves, damped away from the centre.
field = np.sin(9 * np.hypot(np.hypot(x - 0.3, y), z)) + np.sin(9 * np.hypot(np.hypot(x + 0.3, y), z))
field *= np.exp(-2 * (x**2 + y**2 + z**2))
volume = scrim.Volume(field.astype(np.float32), spacing=(1.0, 1.0, 1.0))

image = scrim.render(volume, size=(512, 384), tf="Cool to Warm", opacity="0,0, 0.45,0, 0.5,0.3, 0.55,0, 0.8,0, 1,0.8",
                     azimuth=30, elevation=25, shade=True, output=out, transparent=True)
coverage = float((image[..., 3] > 0.05).mean())
print(f"rendered {volume} to {out}: {image.shape[1]}x{image.shape[0]}, {100 * coverage:.0f} % of the pixels covered")
