"""poise — real-time balance and walking control for humanoids with a parallel ankle.

The maths runs in the C++ core (`poise._core`); this package re-exports it and
adds the robot descriptions, the MuJoCo harness, analysis and the CLI.
"""
# In a build tree the compiled module sits in <build>/python/poise: let both
# directories form the package (no effect on an installed wheel).
__path__ = __import__("pkgutil").extend_path(__path__, __name__)

from ._core import *  # noqa: F401,F403  (AnkleGeometry, ParallelAnkle, RobotModel, ...)
from . import _core, robots  # noqa: E402
from .robots import load_robot  # noqa: E402,F401

__version__ = "0.1.0"
