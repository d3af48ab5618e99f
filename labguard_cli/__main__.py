"""`python -m labguard_cli`: the same entry point as the `labguard` console script."""

import sys

from labguard_cli.main import main

sys.exit(main())
