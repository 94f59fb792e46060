"""``python -m reversibility_cli``: the ``reversibility`` command."""

import sys

from reversibility_cli import main

sys.exit(main())
