import sys

from drumtutor.cli import main

sys.exit(main())
