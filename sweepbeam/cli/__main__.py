"""``python -m sweepbeam.cli``: the same as the ``sweepbeam`` command."""
import sys

from . import main

sys.exit(main())
