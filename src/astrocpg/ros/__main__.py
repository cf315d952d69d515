"""`python -m astrocpg.ros cpg|sim|launch|rtf ...` (the same as `astrocpg ros ...`)."""

import sys

from .cli import main

sys.exit(main(["ros", *sys.argv[1:]]))
