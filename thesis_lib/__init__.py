"""thesis_lib: the shared library behind the notebooks.

A reproduction of G. M. Maciel, *Compensação de Posicionamento Angular de um Manipulador
Robótico Sobre uma Base com Três Graus de Liberdade*, undergraduate thesis, UFJF, 2016.

Radians everywhere inside the library; degrees only at the edges (servo commands and the
tables the thesis prints in degrees). One module per concern:

rotations, kinematics, ik, symbolic        Ch. 2, §5.1 (kinematics half)
sensors, recordings, datasets, normality,
kalman, synthetic                          Ch. 3, §5.2–5.3 (estimation half)
prototype, twin                            §4.3, §5.4 (the real or emulated prototype)
figures                                    one function per thesis figure (``fig24()``)
nbsetup                                    imported first by every notebook
"""
__version__ = "0.1.0"
