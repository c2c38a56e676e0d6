"""``python -m thesis_lib.calibrate``: the board calibration's command line (:mod:`.cli`)."""
import sys

from thesis_lib.devices.calibrate.cli import main

sys.exit(main())
