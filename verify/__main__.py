"""``python -m verify PLAN [--json] [--mjx] [--no-dynamic]``."""

import sys

from verify.cli import main

sys.exit(main())
