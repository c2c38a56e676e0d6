"""Layer data: recordings and the motions they record.

Raw counts ↔ values (Eq 5.1) and calibration, the recording format, the registry of real
third-party recordings (never downloaded), seeded synthetic recordings with their truth, and
seeded ship motion at sea.
"""
