"""`python -m mdrlt ...`: the `mdrlt` command line."""

import sys

from mdrlt.cli import main

if __name__ == "__main__":
    sys.argv[0] = "mdrlt"
    sys.exit(main())
