"""``python -m slitflow.verify [--only NAME] [--out DIR] [--fast]``."""

import sys

from slitflow.verify.cli import main

sys.exit(main(sys.argv[1:]))
