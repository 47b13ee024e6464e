"""``python -m aloa``: the same command line as the ``aloa`` console script."""

import sys

from aloa.cli import main

sys.exit(main())
