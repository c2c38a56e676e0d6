"""Classroom layer: feedback of exercises and the widgets of the notebooks.

The top layer of the package (it may import anything, figures included; nothing in
``thesis_lib`` imports it). :mod:`~thesis_lib.classroom.core` holds the shared machinery;
one module per notebook (``nb01``, ``nb02``, ...) holds that notebook's widget callbacks —
plain functions returning the numbers they display, tested headless — a builder returning
the ``interact`` object (``make_widget()``), and the ``check_…(answer)`` functions of its
exercises. See :mod:`~thesis_lib.classroom.core` for the conventions.
"""
from thesis_lib.classroom import core
from thesis_lib.classroom.core import CheckResult, Readout, check, is_unanswered

__all__ = ["core", "CheckResult", "Readout", "check", "is_unanswered"]
