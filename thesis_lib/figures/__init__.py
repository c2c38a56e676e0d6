"""One function per thesis figure, named after the thesis numbering (``fig24()``).

Each function computes what it needs through the library, draws, saves
``figures/figNN.png`` (and ``.svg``) and returns the matplotlib ``Figure``. Photos of the
real prototype (figures 15, 16, 18, 20, 37) cannot be regenerated; where a figure stands for
one, the model is rendered instead and the docstring says so.

The functions live in one submodule per concern and are re-exported here.

Where the figures are called (``figures/INDEX.md`` is generated from the
notebooks' actual calls)::

    01  fig1()                      # or fig1(azimuth, elevation) of a real satellite (rad)
    02  fig2(), fig6()              # fig6(dh.assign(T0, point, axis)) for another example
    04  fig9(), fig10()             # fig10(sensing.vibratory_gyro(rate, accel))
    07  fig15(), fig16(), fig18(), fig20()
        fig19(studies.i2c_bus.capture_bus())        # the firmware's own I2C traffic
        fig37(rows)                 # rows = studies.table6.table6_experiment(proto)
"""
from thesis_lib.figures._common import save  # noqa: F401
from thesis_lib.figures.kinematics_figs import *  # noqa: F401,F403  (figs 3, 4, 5, 7, 14)
from thesis_lib.figures.ik_figs import *  # noqa: F401,F403  (figs 8, 22-26, 38)
from thesis_lib.figures.sensor_figs import *  # noqa: F401,F403  (figs 11, 27-31)
from thesis_lib.figures.kalman_figs import *  # noqa: F401,F403  (figs 12, 13, 32-36)
from thesis_lib.figures.prototype_figs import *  # noqa: F401,F403  (figs 17, 21)
from thesis_lib.figures.diagram_figs import *  # noqa: F401,F403  (figs 1, 2, 6, 9, 10)
from thesis_lib.figures.rendering_figs import *  # noqa: F401,F403  (figs 15, 16, 18, 20, 37: renderings for photos)
from thesis_lib.figures.bus_figs import *  # noqa: F401,F403  (fig 19: decoded I2C traffic)
