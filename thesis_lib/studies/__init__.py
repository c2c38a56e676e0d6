"""Layer studies: the experiments that run the library end to end and produce the results.

One module per study; each imports what it runs (ik, kalman, prototype, …) and nothing above
it (figures draw what a study returns). Import the module you need::

    from thesis_lib.studies import case2, table6
    runs = case2.eta_zeta_study(arm, eta, zeta)

ARCHITECTURE.md lists every study with the first line of its docstring.
"""
