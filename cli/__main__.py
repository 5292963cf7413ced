"""``python -m cli``: the ``armplan`` command."""

import sys

from . import main

sys.exit(main())
