"""``python -m mecanum``: the command line, as :func:`mecanum.cli.console`."""

from __future__ import annotations

if __name__ == "__main__":
    import sys

    from mecanum.cli import console

    sys.exit(console())
