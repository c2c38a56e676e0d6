"""Layer core: the mathematics and the hardware facts everything else stands on.

Angles and their wraps, rotations and Euler ZYX (Ch. 2), the sympy derivations, the frames of
Figure 1 (topocentric, geostationary look angles) and the hardware as data (pins, servo law,
the GY-87's chips). Imports nothing of ``thesis_lib`` but ``paths``.
"""
