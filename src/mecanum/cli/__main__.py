"""``python -m mecanum.cli``: the command line, as :func:`mecanum.cli.main`."""

from __future__ import annotations

if __name__ == "__main__":
    import sys

    from mecanum.cli import main

    sys.exit(main())
