"""Studies: the experiments that run the library end to end and produce the thesis's results.

One module per study; each imports what it runs (ik, kalman, prototype, …) and nothing above
it (figures draw what a study returns). Import the module you need::

    from thesis_lib.studies import case2, table6
    runs = case2.eta_zeta_study(arm, eta, zeta)

:mod:`~thesis_lib.studies.case2`            Case II of Appendix B, the η–ζ study (§5.1.2–5.1.3)
:mod:`~thesis_lib.studies.guard_rounding`   how often Appendix B's ``det == 0`` guard fires
:mod:`~thesis_lib.studies.table6`           the Table 6 check of §5.4 (convention search)
:mod:`~thesis_lib.studies.kalman_tuning`    the tuning cases, bias study and RMSE study (§5.3)
:mod:`~thesis_lib.studies.hil`              host-in-the-loop experiments on the emulated prototype
:mod:`~thesis_lib.studies.onboard_pointing`          onboard pointing vs host-in-the-loop, true error (issue 11)
:mod:`~thesis_lib.studies.tables`           writing a result table next to the figures
:mod:`~thesis_lib.studies.estimators`       orientation estimators on BROAD, the onboard tuning
:mod:`~thesis_lib.studies.qfilter_replay`   a BROAD trial replayed through the emulated prototype

A new study (sea pointing, estimator comparison, onboard vs host …) is a new module here;
the layer table of ``tests/test_architecture.py`` already admits ``thesis_lib.studies.*``.
"""
