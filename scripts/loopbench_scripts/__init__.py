"""Shared code of loopbench's orchestration scripts (scripts/sweep.py, scripts/regress.py).

Python 3 standard library, numpy and matplotlib only (Debian's /usr/bin/python3).
Modules: errors and json_fields (bad input as one line), dotted (dotted keys), sweep_file (the
sweep JSON), grid (expansion), plan (datasets and run folders), execute (one run), backends
(how runs are launched: a local process pool, or Slurm job arrays), results, plots, report, regression.
"""
