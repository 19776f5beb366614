"""``python -m sizer``: the same command line as ``sizer``."""

from .cli import main

raise SystemExit(main())
