"""gearwear: surface wear and nonlinear dynamics of high-contact-ratio spur gears.

The gear pair's geometry, its mesh stiffness (potential-energy method), Archard wear of both
profiles, one trajectory of the gear dynamics (RK4) with its Poincaré section, spectrum,
Lyapunov exponent and class, and ensembles (sweeps, Monte Carlo samples) on the CPU or a GPU.
Every function calls the Rust library the ``gearwear`` command line calls, so results equal
the CLI's ``--json`` output for the same inputs. Arrays are numpy arrays handed over without
copying; long calls release the GIL; bad input raises ``ValueError`` naming the field.

>>> import gearwear
>>> gearwear.geometry()["contact_ratio"]          # the study's pair: 2.23
>>> sim = gearwear.simulate(load=0.08, periods=600, transient=300)
>>> sim["label"], sim["poincare"].shape           # ('periodic-1', (300, 2))
"""

from ._gearwear import (
    GPU_BACKEND,
    Config,
    __version__,
    classify,
    contact,
    ensemble,
    geometry,
    runup,
    simulate,
    stiffness,
    version_info,
    wear,
    wear_dynamic_duty,
)

__all__ = [
    "Config",
    "GPU_BACKEND",
    "__version__",
    "classify",
    "contact",
    "ensemble",
    "geometry",
    "runup",
    "simulate",
    "stiffness",
    "version_info",
    "wear",
    "wear_dynamic_duty",
]
