"""Layer arm: the RRR arm on its rotating base.

The DH model and the pointing with its Jacobian (§2.4, Eq 2.9, 2.10, 4.1), the DH frame
assignment of Figure 6, and the inverse-kinematics solvers (§2.5, Appendix B and beyond).
"""
