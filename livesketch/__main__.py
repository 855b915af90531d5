"""``python -m livesketch`` is the ``livesketch`` command."""

import sys

from livesketch.cli import main

sys.exit(main())
