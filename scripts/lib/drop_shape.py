"""The shape of a drop frame written by `pcsph run` (PLY): the largest distance of a particle
from the centroid against the radius of the sphere of the drop's volume, and the inertia
anisotropy (largest minus smallest principal moment over their mean, as `pcsph validate drop`):
    python3 scripts/lib/drop_shape.py FRAME.ply SPACING"""
import math
import sys

import numpy as np

from ply_frames import read_frame

path, spacing = sys.argv[1], float(sys.argv[2])
time, cols = read_frame(path)
x = np.column_stack([cols["x"], cols["y"], cols["z"]]).astype(float)
d = x - x.mean(axis=0)
r2 = (d * d).sum(axis=1)
inertia = np.eye(3) * r2.sum() - d.T @ d
e = np.linalg.eigvalsh(inertia)
radius = (3.0 * len(x) * spacing**3 / (4.0 * math.pi)) ** (1.0 / 3.0)
print(f"t = {time:g} s: {len(x)} particles, largest radius {1e3 * math.sqrt(r2.max()):.2f} mm against"
      f" R = {1e3 * radius:.2f} mm (the sphere of N dx³), inertia anisotropy {(e[2] - e[0]) / e.mean():.3f}")
