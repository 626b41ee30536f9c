"""``python -m halfcar_mj`` runs the ``halfcar`` command."""

import sys

from halfcar_mj.cli import main

sys.exit(main())
