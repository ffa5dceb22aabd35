"""``python -m fabricdrape``: see fabricdrape.cli."""

import sys

from .cli import main

sys.exit(main())
