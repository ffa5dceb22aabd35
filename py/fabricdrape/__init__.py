"""fabricdrape: physically based cloth draping on measured fabric.

The fabric is an orthotropic shell described by what a textile lab measures (Wu, Au & Yuen
2003): tensile, shear and bending moduli, Poisson ratios and areal density, in SI units.

    >>> import fabricdrape
    >>> cotton = fabricdrape.fabrics.get("cotton")
    >>> round(cotton.D45, 1)  # N/m
    695.8
"""

from . import fabrics
from .errors import InvalidInputError, SimulationError
from .fabric import Fabric

__version__ = "0.1.0"
__all__ = ["Fabric", "fabrics", "InvalidInputError", "SimulationError", "__version__"]
