"""``python -m bench [--quick] [--json] [--out FILE]``: runs :mod:`mecanum.benchmarks`."""

from __future__ import annotations

import sys

from mecanum.benchmarks.runner import main

if __name__ == "__main__":
    sys.exit(main())
