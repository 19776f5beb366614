"""``python -m sizer.cli``: the same as the ``sizer`` command."""

from . import main

if __name__ == "__main__":      # not when a spawned worker process imports it as __mp_main__
    raise SystemExit(main())
