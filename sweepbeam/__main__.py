"""``python -m sweepbeam``: the same as the ``sweepbeam`` command."""
import sys

from .cli import main

sys.exit(main())
