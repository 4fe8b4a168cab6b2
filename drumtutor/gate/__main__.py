"""``python -m drumtutor.gate``: see drumtutor/gate/run.py."""
import sys

from drumtutor.gate.run import main

sys.exit(main())
