import sys

from pyharness.cli import main

sys.exit(main())
