"""``python -m slitflow.io convert ...`` (same as ``slitflow convert``)."""

import sys

from slitflow.io.cli import main

sys.exit(main())
