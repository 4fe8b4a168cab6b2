"""``python -m drumtutor``: the same as the ``drumtutor`` command."""
from drumtutor.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
