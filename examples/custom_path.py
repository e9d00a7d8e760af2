"""Follow a path given by two level surfaces typed as strings, in a few lines of Python.

The path is a tilted ellipse: the cylinder x²/9 + y²/4 = 1 cut by the plane z = 0.2 x.
Run ``python examples/custom_path.py`` (set VFOADR_EXAMPLE_T to shorten the horizon).
"""

import os

import numpy as np

from vfoadr.control import ControllerParams
from vfoadr.paths import ExpressionPath, check_path
from vfoadr.simulation.closed_loop import simulate_closed_loop
from vfoadr.simulation.metrics import distance_to_path
from vfoadr.vehicles import paper_ellipsoid

path = ExpressionPath("x**2/a**2 + y**2/b**2 - 1", "z - c*x", {"a": 3.0, "b": 2.0, "c": 0.2})
eta0 = np.array(
    [3.5, 0.0, 0.7, 0.0, 0.0, -np.pi / 4]
)  # about 0.5 m off the path, 45° off the tangent

check = check_path(path, along=(eta0[:3], 20.0))
assert check.ok, check.summary()

t_final = float(os.environ.get("VFOADR_EXAMPLE_T", "60"))
result = simulate_closed_loop(
    paper_ellipsoid(), path, ControllerParams(h=2e-3), eta0, t_final=t_final, decimation=50
)
d = distance_to_path(result, path)
print(f"distance to the path: start {d[0]:.3f} m, end {d[-1]:.4f} m")
