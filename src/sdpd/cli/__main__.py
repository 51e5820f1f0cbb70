"""``python -m sdpd.cli``: the same as the ``sdpd`` command."""
import sys

from . import main

sys.exit(main())
