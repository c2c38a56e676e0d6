"""Layer estimators: from noisy readings to an attitude.

Noise statistics and Shapiro–Wilk (§5.2), the thesis's 2-state Kalman filter (§3.3), scoring
and tuning filters against truth (§5.3), and the orientation estimators behind one call
(:func:`thesis_lib.estimators.orientation.estimate`), the firmware's quaternion filter among them.
"""
