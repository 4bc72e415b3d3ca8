"""``python -m coopik``: the ``coopik`` command."""

from coopik.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
