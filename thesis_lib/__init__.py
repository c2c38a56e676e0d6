"""thesis_lib: the shared library behind the notebooks.

A reproduction of G. M. Maciel, *Compensação de Posicionamento Angular de um Manipulador
Robótico Sobre uma Base com Três Graus de Liberdade*, undergraduate thesis, UFJF, 2016.

Radians everywhere inside the library; degrees only at the edges (servo commands and the
tables the thesis prints in degrees). A base attitude is (roll, pitch, yaw) everywhere; every
angle wrap returns (−π, π]. One module per concern, in layers that import only downwards
(``ARCHITECTURE.md``; checked by ``tests/test_architecture.py``):

foundation        paths, angles, rotations, symbolic                  Ch. 2 (math)
data              conditioning, recordings, datasets, synthetic       §5.2, Eq 5.1 (counts)
sensors           sensors                                             §3.2 (tilt, heading)
estimators        normality, kalman, tuning                           §3.3, §5.2–5.3
kinematics        kinematics                                          §2.4, Eq 4.1
ik                ik (thesis, dls, closed_form, sympy_loop)           §2.5, §5.1, App. B
devices           twin, protocol, prototype                           §4.3 (real or emulated)
studies           studies (case2, table6, kalman_tuning, hil, …)      §5.1–5.4 end to end
figures           figures                                             one function per figure
notebook support  nbsetup                                             imported first by notebooks
"""
__version__ = "0.1.0"
