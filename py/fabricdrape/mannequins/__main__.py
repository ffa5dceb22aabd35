"""``python -m fabricdrape.mannequins build [DIR]``: regenerate the committed library."""

import sys
from pathlib import Path

from .library import build


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] != "build" or len(argv) > 2:
        print("usage: python -m fabricdrape.mannequins build [DIR]", file=sys.stderr)
        return 2
    build(Path(argv[1]) if len(argv) == 2 else None)
    return 0


if __name__ == "__main__":
    sys.exit(main())
