"""``python -m sb3_rsm.experiments``: reproduce the thesis's learning-curve figures (see :mod:`sb3_rsm.experiments`)."""

from __future__ import annotations

import os

# one BLAS thread per worker: parallelism is across runs (set before NumPy is imported)
for _name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_name, "1")

from sb3_rsm.experiments.cli import main  # noqa: E402

if __name__ == "__main__":
    main()
