"""``python -m slitflow.cli ...`` (the same as the ``slitflow`` command)."""

import sys

from slitflow.cli import main

sys.exit(main())
