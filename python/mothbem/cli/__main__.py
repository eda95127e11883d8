"""``python -m mothbem.cli``."""

import sys

from mothbem.cli.app import main

sys.exit(main())
