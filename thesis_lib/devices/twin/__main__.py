"""``python -m thesis_lib.twin`` (also ``python -m thesis_lib.devices.twin``)."""
from thesis_lib.devices.twin.cli import main

raise SystemExit(main())
