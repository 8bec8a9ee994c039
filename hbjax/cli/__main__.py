"""``python -m hbjax.cli``: the ``hbjax`` command."""

from . import main

raise SystemExit(main())
