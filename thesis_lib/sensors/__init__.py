"""Layer sensors: what the sensors measure and how.

:mod:`~thesis_lib.sensors.attitude` turns accelerometer and magnetometer readings into tilt
(Eq 3.6–3.7) and heading (Eq 3.11); :mod:`~thesis_lib.sensors.mems` models how a MEMS
accelerometer and a vibratory gyroscope sense (§3.1, Figures 9–10).
"""
