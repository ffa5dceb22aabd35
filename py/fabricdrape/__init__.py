"""fabricdrape: physically based cloth draping on measured fabric.

The fabric is an orthotropic shell described by what a textile lab measures (Wu, Au & Yuen
2003): tensile, shear and bending moduli, Poisson ratios and areal density, in SI units.

    >>> import fabricdrape
    >>> cotton = fabricdrape.fabrics.get("cotton")
    >>> round(cotton.D45, 1)  # N/m
    695.8
"""

import os as _os

# OpenBLAS's thread pool (numpy's BLAS; the core's factorisations once ran on it too) was
# 24x slower on a busy 2-core machine (15 s instead of 0.6 s for 33 factorisations of a
# 25 x 25 cloth), so unless the user chose otherwise it runs single-threaded. It must be set
# before numpy or the native core load OpenBLAS.
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from . import fabrics  # noqa: E402
from .body import Body, BodyReport  # noqa: E402
from .body_io import load_body  # noqa: E402
from .errors import InvalidInputError, SimulationError  # noqa: E402
from .fabric import Fabric  # noqa: E402

__version__ = "0.1.0"
__all__ = ["Body", "BodyReport", "Fabric", "fabrics", "load_body", "InvalidInputError",
           "SimulationError", "__version__"]
