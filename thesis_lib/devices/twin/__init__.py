"""The emulated prototype: the firmware's real ELF on simavr with an emulated GY-87 (§4.3).

:mod:`~thesis_lib.devices.twin.harness` starts the harness process ``firmware/twin/build/twin``
and drives it (:class:`Twin`); :mod:`~thesis_lib.devices.twin.logs` reads what it writes
(servo log, truth log, cycle profile); :mod:`~thesis_lib.devices.twin.cli` is
``python -m thesis_lib.twin``. Everything public is re-exported here::

    from thesis_lib.twin import Twin
    with Twin(attitude=(0.1, 0.0, 0.5)) as tw:
        print(tw.port)
"""
from thesis_lib.devices.twin.cli import main
from thesis_lib.devices.twin.harness import (BYTE_S_REAL, BYTE_S_SIM, DEFAULT_ELF, F_CPU,
                                             OPTIBOOT_HEX, PHASES, RAM_START, SERVO_DEADBAND_US,
                                             SERVO_MAX_US, SERVO_MIN_US, SERVO_TAU_S,
                                             STACK_MIN_FREE, TWIN_BIN, Twin, TwinError, build,
                                             find_firmware, hs422_speed_dps, joint_from_width,
                                             static_data_end)
from thesis_lib.devices.twin.logs import (Profile, ServoEvent, TruthLog, read_servo_log,
                                          read_truth_log)

__all__ = ["TWIN_BIN", "DEFAULT_ELF", "OPTIBOOT_HEX", "RAM_START", "STACK_MIN_FREE",
           "static_data_end", "PHASES", "BYTE_S_SIM", "BYTE_S_REAL", "F_CPU",
           "SERVO_MIN_US", "SERVO_MAX_US", "SERVO_TAU_S", "SERVO_DEADBAND_US",
           "TwinError", "ServoEvent", "Profile", "TruthLog", "Twin",
           "build", "find_firmware", "read_servo_log", "read_truth_log", "joint_from_width",
           "hs422_speed_dps", "main"]
