"""The pre-registered confirmatory test of the paper's claims (docs/PREREGISTRATION.md).

`design` fixes what runs (points, replicas, the seed) and the thresholds; `peaks` the smoothed optimum and its
bootstrap; `measures` the cells and the effects built from them; `paper` the claims and their tests; `run` the
resumable run on a local process pool; `summary` the verdict table. Nothing here chooses anything from the
confirmatory rows: every window, cell and threshold is fixed in `design`.
"""
