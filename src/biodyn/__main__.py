"""``python -m biodyn ...``: the same command line as the ``biodyn`` script (for a venv whose
scripts folder is not on PATH, or to pick the interpreter explicitly)."""

from __future__ import annotations

import sys

from biodyn.cli import main

if __name__ == "__main__":  # pragma: no branch - run as a module only
    sys.exit(main())
