"""python -m quadmc_report RESULTS.h5 -o DIR"""

import sys

from .cli import main

sys.exit(main())
