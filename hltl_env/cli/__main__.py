"""``python -m hltl_env.cli``: the ``hltl`` command."""

import sys

from hltl_env.cli import main

sys.exit(main())
