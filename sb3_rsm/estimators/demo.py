"""Monte-Carlo demo of the gradient estimators in the thesis's linear-Gaussian model.

Run ``python -m sb3_rsm.estimators.demo [--runs R] [--n N] [--seed S] [--report PATH]``; ``--report PATH`` also
writes the tables as a Markdown page headed by the command that produced it (without ``--report``).

Model (T = 1, Lawrence 2009, sections 4.2.1 and 5.2.2): rows of Psi ~ N(0, Sigma), rows of the sensor
matrix S ~ N(0, Sigma_s) independent of Psi, and

    f = Psi a + b 1_n + S a_s + w,   var w = sigma^2,   sigma_v^2 = a_s^T Sigma_s a_s + sigma^2.

The true gradient is Sigma a, the true natural gradient a. For every method the demo draws R batches of
n trials, calls ``estimate`` once per batch, and prints the Monte-Carlo mean error against the method's
target and the trace of the empirical covariance next to the thesis's formula where there is one.
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sb3_rsm.estimators import METHODS, estimate, estimator_spec, min_trials


@dataclass(frozen=True)
class Model:
    sigma_psi: np.ndarray
    a: np.ndarray
    b: float
    sigma: float
    a_s: np.ndarray
    sigma_s: np.ndarray

    @property
    def sigma_v2(self) -> float:
        return float(self.a_s @ self.sigma_s @ self.a_s + self.sigma**2)


MODEL = Model(
    sigma_psi=np.array([[1.0, 0.3], [0.3, 0.5]]),
    a=np.array([1.5, -1.0]),
    b=2.0,
    sigma=0.5,
    a_s=np.array([1.0, 0.6]),
    sigma_s=np.diag([1.0, 2.0]),
)


def formulas(m: Model, n: int) -> dict[str, tuple[float, str]]:
    """Thesis traces of the covariance, with where they come from; methods without one are absent."""
    d, d_s = m.a.shape[0], m.a_s.shape[0]
    tr, tr_inv = np.trace(m.sigma_psi), np.trace(np.linalg.inv(m.sigma_psi))
    grad = m.sigma_psi @ m.a
    eq_4_5 = ((m.a @ m.sigma_psi @ m.a) * tr + grad @ grad + (m.b**2 + m.sigma_v2) * tr) / n
    out = {
        "reinforce": (eq_4_5, "eq. 4.5"),
        "gpomdp": (eq_4_5, "eq. 4.5 (T = 1)"),
        "rsm": (m.sigma_v2 / n * tr, "sigma_v^2/n tr Sigma (true rho)"),
        "rsm_sensor": (m.sigma**2 / n * tr, "sigma^2/n tr Sigma (true rho)"),
    }
    if n > d + 1:
        out["natural"] = ((m.b**2 + m.sigma_v2) * tr_inv / (n - d - 1), "eq. 5.1")
        out["natural_rsm"] = (m.sigma_v2 * tr_inv / (n - d - 1), "4.2.2, true beta")
        out["natural_baseline"] = (m.sigma_v2 * tr_inv / (n - d - 1), "4.2.2, true beta")
    if n > d + d_s + 2:
        out["natural_sensor"] = (m.sigma**2 * tr_inv / (n - d - d_s - 2), "eq. 5.3 + intercept")
    return out


def draw(m: Model, rng: np.random.Generator, runs: int, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    d, d_s = m.a.shape[0], m.a_s.shape[0]
    psi = rng.standard_normal((runs, n, d)) @ np.linalg.cholesky(m.sigma_psi).T
    sensors = rng.standard_normal((runs, n, d_s)) @ np.linalg.cholesky(m.sigma_s).T
    f = psi @ m.a + m.b + sensors @ m.a_s + m.sigma * rng.standard_normal((runs, n))
    return psi[:, :, None, :], f[:, :, None], sensors


def simulate(m: Model, runs: int, n: int, seed: int) -> dict[str, np.ndarray]:
    """(runs, d) estimates per method, all methods on the same batches."""
    psi, f, sensors = draw(m, np.random.default_rng(seed), runs, n)
    d, d_s = m.a.shape[0], m.a_s.shape[0]
    out = {}
    for method in METHODS:
        if n < min_trials(method, 1, d, d_s):
            continue  # the contract's counting rule (T = 1): too few trials for this method
        s = sensors if estimator_spec(method).needs_sensors else [None] * runs
        out[method] = np.array([estimate(method, psi[r], f[r], m.sigma_psi, s[r]) for r in range(runs)])
    return out


def rows(m: Model, results: dict[str, np.ndarray], n: int) -> list[tuple]:
    """Per method: (method, target name, |mean - target|, its SE, tr Cov (MC), its SE, thesis trace or nan, source)."""
    runs = next(iter(results.values())).shape[0]
    thesis = formulas(m, n)
    out = []
    for method, g in results.items():
        natural = method.startswith("natural")
        target = m.a if natural else m.sigma_psi @ m.a
        err = np.linalg.norm(g.mean(axis=0) - target)
        err_se = np.linalg.norm(g.std(axis=0, ddof=1)) / np.sqrt(runs)
        sq = ((g - g.mean(axis=0)) ** 2).sum(axis=1)
        tr, tr_se = sq.mean() * runs / (runs - 1), sq.std(ddof=1) / np.sqrt(runs)
        value, source = thesis.get(method, (np.nan, ""))
        out.append((method, "a" if natural else "Sigma a", err, err_se, tr, tr_se, value, source))
    return out


def table(m: Model, results: dict[str, np.ndarray], n: int) -> str:
    header = (
        f"{'method':<17}{'target':>8}{'|mean-target|':>15}{'(SE)':>9}{'tr Cov (MC)':>13}{'(SE)':>9}"
        f"{'thesis':>9}{'MC/thesis':>11}  formula"
    )
    lines = [header, "-" * (len(header) + 28)]
    for method, name, err, err_se, tr, tr_se, value, source in rows(m, results, n):
        ratio = f"{tr / value:11.3f}" if np.isfinite(value) else f"{'':>11}"
        shown = f"{value:9.4f}" if np.isfinite(value) else f"{'-':>9}"
        lines.append(f"{method:<17}{name:>8}{err:15.4f}{err_se:9.4f}{tr:13.4f}{tr_se:9.4f}{shown}{ratio}  {source}")
    return "\n".join(lines)


def markdown_table(m: Model, results: dict[str, np.ndarray], n: int) -> str:
    """:func:`table` as a Markdown table."""
    lines = [
        "| method | target | \\|mean - target\\| | (SE) | tr Cov (MC) | (SE) | thesis | MC / thesis | formula |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for method, name, err, err_se, tr, tr_se, value, source in rows(m, results, n):
        thesis = (f"{value:.4f}", f"{tr / value:.3f}") if np.isfinite(value) else ("-", "")
        cells = [f"`{method}`", name, f"{err:.4f}", f"{err_se:.4f}", f"{tr:.4f}", f"{tr_se:.4f}", *thesis, source]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def contrast_rows(m: Model, results: dict[str, np.ndarray], n: int) -> tuple[float, list[tuple[str, float]]]:
    """natural_sensor's covariance trace and the three formulas it could be confused with (label, trace)."""
    d, d_s = m.a.shape[0], m.a_s.shape[0]
    tr_inv = np.trace(np.linalg.inv(m.sigma_psi))
    g = results["natural_sensor"]
    tr = ((g - g.mean(axis=0)) ** 2).sum(axis=1).mean() * len(g) / (len(g) - 1)
    rows = [
        ("eq. 5.1, sensors ignored: (b^2 + sigma_v^2) tr Sigma^-1 / (n-d-1)", (m.b**2 + m.sigma_v2) * tr_inv / (n - d - 1))
    ]
    if n > d + d_s + 1:
        rows.append(
            (
                "eq. 5.3, no intercept: (b^2 + sigma^2) tr Sigma^-1 / (n-d-d_s-1)",
                (m.b**2 + m.sigma**2) * tr_inv / (n - d - d_s - 1),
            )
        )
    if n > d + d_s + 2:
        rows.append(("with intercept: sigma^2 tr Sigma^-1 / (n-d-d_s-2)", m.sigma**2 * tr_inv / (n - d - d_s - 2)))
    return float(tr), rows


def sensor_contrast(m: Model, results: dict[str, np.ndarray], n: int) -> str:
    """natural_sensor's covariance against the three formulas it could be confused with."""
    if "natural_sensor" not in results:
        return ""
    tr, rows = contrast_rows(m, results, n)
    lines = [f"natural_sensor: tr Cov (MC) = {tr:.4f}"]
    lines += [f"  {label:<70}{value:9.4f}   MC/formula = {tr / value:6.3f}" for label, value in rows]
    return "\n".join(lines)


def report_text(m: Model, results: dict[str, np.ndarray], args: argparse.Namespace, command: str) -> str:
    """The Markdown page of a run: the command, the model, the table and natural_sensor's contrast."""
    lines = [
        "## The estimators against the thesis's variance formulas",
        "",
        f"`{command}`",
        "",
        f"Linear-Gaussian model, T = 1, f = Psi a + b + S a_s + w: d = {m.a.size}, d_s = {m.a_s.size}, n = {args.n} "
        f"trials per batch, {args.runs} batches, seed {args.seed}; Sigma = {m.sigma_psi.tolist()}, a = {m.a.tolist()}, "
        f"b = {m.b}, sigma = {m.sigma}, a_s = {m.a_s.tolist()}, Sigma_s = {m.sigma_s.tolist()}, "
        f"sigma_v^2 = {m.sigma_v2:.3f}. Traces of the covariance; SE: Monte-Carlo standard errors.",
        "",
        markdown_table(m, results, args.n),
    ]
    if "natural_sensor" in results:
        tr, contrast = contrast_rows(m, results, args.n)
        lines += ["", f"`natural_sensor` (tr Cov (MC) = {tr:.4f}) against the formulas it could be confused with:", ""]
        lines += ["| formula | trace | MC / formula |", "|---|---|---|"]
        lines += [f"| {label} | {value:.4f} | {tr / value:.3f} |" for label, value in contrast]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=4000, help="Monte-Carlo batches per method (default 4000)")
    parser.add_argument("--n", type=int, default=12, help="policy trials per batch (default 12)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--report", type=Path, default=None, help="also write the tables as a Markdown page here")
    args = parser.parse_args(argv)
    if args.runs < 2 or args.n < 1:
        parser.error("--runs must be >= 2 and --n >= 1")

    m = MODEL
    print("Linear-Gaussian model, T = 1:  f = Psi a + b + S a_s + w")
    print(f"  d = {m.a.size}, d_s = {m.a_s.size}, n = {args.n} trials per batch, {args.runs} batches, seed {args.seed}")
    print(f"  Sigma = {m.sigma_psi.tolist()}, a = {m.a.tolist()}, b = {m.b}, sigma = {m.sigma}")
    print(
        f"  a_s = {m.a_s.tolist()}, Sigma_s = {m.sigma_s.tolist()}, sigma_v^2 = a_s^T Sigma_s a_s + sigma^2 = {m.sigma_v2:.3f}"
    )
    print(f"  true gradient Sigma a = {(m.sigma_psi @ m.a).round(4).tolist()}, natural gradient a = {m.a.tolist()}")
    print()
    start = time.perf_counter()
    results = simulate(m, args.runs, args.n, args.seed)
    print(table(m, results, args.n))
    skipped = [method for method in METHODS if method not in results]
    if skipped:
        print(f"skipped (too few trials for the contract's counting rule): {', '.join(skipped)}")
    contrast = sensor_contrast(m, results, args.n)
    print(f"\n{contrast}\n" if contrast else "")
    bias = np.linalg.norm(m.sigma_psi @ m.a) / args.n
    print(f"mean_baseline is biased by -Sigma a / n exactly (|bias| = {bias:.4f}), baseline (eq. 2.9) and")
    print("natural_baseline by O(1/n); the other methods are unbiased in this model. Formulas marked 'true rho' /")
    print("'true beta' hold for the model's exact RSM parameters; fitted from the batch, the covariance approaches")
    print("them from above as n grows. The SE of a covariance trace is itself noisy for the inverse-Wishart tails.")
    print(f"({time.perf_counter() - start:.1f} s)")
    if args.report is not None:
        from envs._pages import recorded_command  # the one way every results page records its command

        command = recorded_command("sb3_rsm.estimators.demo", argv)
        args.report.parent.mkdir(parents=True, exist_ok=True)
        args.report.write_text(report_text(m, results, args, command))


if __name__ == "__main__":
    main()
