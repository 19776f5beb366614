"""``python -m sizer``: the same as the ``sizer`` command."""

from .cli import main

raise SystemExit(main())
