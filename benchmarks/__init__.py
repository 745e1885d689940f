"""The benchmarks a user runs, each a command with one question and a results file: ``python -m benchmarks.peers``
(sb3-rsm against peers, tuned), ``benchmarks.untuned`` (every method at its library's defaults),
``benchmarks.tuned`` (each method's configuration chosen on design seeds, scored on held-out ones),
``benchmarks.gradient_quality``, ``benchmarks.sensor_memory``, ``benchmarks.step_rules``, ``benchmarks.trials``,
``benchmarks.estimators``, ``benchmarks.policy_forward`` and ``benchmarks.tune_plain_step``.

Run them from the repository root (``python -m benchmarks.<name> --help``). Importing this package imports nothing
else, so a benchmark may set thread-count variables before NumPy loads (``benchmarks.estimators`` does).
"""
