#!/usr/bin/env python3
"""Regenerate, or check, all committed reference data in verification/data/.

    python verification/generate.py                 # (re)write verification/data/<name>/...
    python verification/generate.py --check         # regenerate into a temporary folder and compare
    python verification/generate.py --only skfem    # one generator (by data folder or module name)

Each generator is a module in verification/python/ exposing ``generate(outdir) -> list[Path]`` that
writes only below ``outdir/<name>/``. A generator whose module does not exist yet is skipped with a
message. The check compares numbers with a relative tolerance (--rtol) and every other token and every
``#`` comment line exactly, and reports missing and extra files; it exits 1 on any difference.

A column that is a small difference of large numbers (e.g. a relative change |x1 - x0| / |x0|) is
ill-conditioned: the last bit of x0 and x1, which numpy's SIMD kernels may set differently on another
machine, moves it in proportion to the size of x0 and x1, not to its own. Its generator declares that
size in a header line ``# check scale: <column>=<scale>, ...``; such an entry v is then compared to
within ``max(rtol |v|, ROUNDOFF scale)``, i.e. a difference is judged against what it differences.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import pathlib
import shutil
import sys
import tempfile

# Single-threaded BLAS: deterministic and light on a shared machine. Set before any
# generator imports numpy.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

HERE = pathlib.Path(__file__).resolve().parent
DATA = HERE / "data"
MODULES = HERE / "python"

# data folder name -> generator module in verification/python/
GENERATORS = {
    "skfem": "skfem_beams",
    "ase": "ase_slabs",
}

DEFAULT_RTOL = 1e-9
# Entries smaller than SCALE_FLOOR times the largest magnitude in their column are compared relative
# to that floor (round-off on a value that should be ~0 is not a difference).
SCALE_FLOOR = 1e-6
MAX_REPORTED = 5
# Relative rounding allowed on the quantities a declared difference column differences ("# check
# scale:" header line): some 1e4 ulp, ample for last-bit differences of elementwise kernels in sums
# of condition number up to ~100, and 1e3 below the smallest such difference committed (2.7e-11).
ROUNDOFF = 1e-12
CHECK_SCALE_PREFIX = "# check scale:"


def declared_scales(lines: list[str]) -> dict[str, float]:
    """Column name -> scale of what it differences, from ``# check scale: a=1, b=2.5 (comment)``."""
    scales: dict[str, float] = {}
    for line in lines:
        if not line.startswith(CHECK_SCALE_PREFIX):
            continue
        body = line[len(CHECK_SCALE_PREFIX) :].split("(")[0]
        for item in body.split(","):
            name, _, value = item.strip().partition("=")
            if not name or _number(value) is None:
                raise ValueError(f"malformed {CHECK_SCALE_PREFIX!r} entry {item.strip()!r} in {line!r}")
            scales[name.strip()] = float(value)
    return scales


def select(only: list[str] | None) -> list[str]:
    if not only:
        return list(GENERATORS)
    chosen = []
    for name in only:
        matches = [k for k, mod in GENERATORS.items() if name in (k, mod)]
        if not matches:
            known = ", ".join(f"{k} ({m})" for k, m in GENERATORS.items())
            sys.exit(f"generate.py: unknown generator {name!r}; known: {known}")
        chosen += [m for m in matches if m not in chosen]
    return chosen


def load(name: str):
    module = GENERATORS[name]
    if not (MODULES / f"{module}.py").exists():
        return None
    if str(MODULES) not in sys.path:
        sys.path.insert(0, str(MODULES))
    return importlib.import_module(module)


def files_below(folder: pathlib.Path) -> set[str]:
    if not folder.exists():
        return set()
    return {
        p.relative_to(folder).as_posix()
        for p in folder.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts
    }


def run_generator(name: str, outdir: pathlib.Path) -> list[str] | None:
    """Run one generator into outdir; return the files it wrote below outdir/name, or None if skipped."""
    mod = load(name)
    if mod is None:
        print(f"[{name}] skipped: verification/python/{GENERATORS[name]}.py does not exist yet")
        return None
    print(f"[{name}] running {GENERATORS[name]}.generate({outdir})", flush=True)
    written = [pathlib.Path(p).resolve() for p in mod.generate(outdir)]
    target = (outdir / name).resolve()
    stray = [p for p in written if target not in p.parents]
    if stray:
        sys.exit(f"[{name}] wrote outside {target}: {', '.join(map(str, stray))}")
    found = files_below(target)
    unlisted = found - {p.relative_to(target).as_posix() for p in written}
    if unlisted:
        print(f"[{name}] note: files not in the returned list: {', '.join(sorted(unlisted))}")
    print(f"[{name}] {len(found)} file(s) in {target}")
    return sorted(found)


# ---- comparison -------------------------------------------------------------------------------------


def _number(token: str) -> float | None:
    try:
        return float(token)
    except ValueError:
        return None


def _split(line: str) -> list[str]:
    return [t.strip() for t in line.split(",")]


def compare_text_table(new: pathlib.Path, old: pathlib.Path, rtol: float) -> list[str]:
    """Compare two CSV-like files: comment lines and non-numeric tokens exactly, numbers to rtol."""
    a = new.read_text(encoding="utf-8").splitlines()
    b = old.read_text(encoding="utf-8").splitlines()
    problems: list[str] = []
    if len(a) != len(b):
        problems.append(f"line count {len(a)} (regenerated) vs {len(b)} (committed)")
    n = min(len(a), len(b))
    # Declared difference scales, by column index (from the committed file: its header is what the
    # regenerated one is compared against; a changed header line is reported below anyway).
    names = next((_split(line) for line in b if not line.startswith("#")), [])
    declared = declared_scales(b)
    unknown = sorted(set(declared) - set(names))
    if unknown:
        problems.append(f"{CHECK_SCALE_PREFIX!r} names unknown column(s): {', '.join(unknown)}")
    diff_scale = {j: declared[c] for j, c in enumerate(names) if c in declared}
    # Column scales over numeric rows, for the floor on tiny entries.
    scale: dict[int, float] = {}
    for lines in (a, b):
        for line in lines:
            if line.startswith("#"):
                continue
            for j, tok in enumerate(_split(line)):
                v = _number(tok)
                if v is not None and math.isfinite(v):
                    scale[j] = max(scale.get(j, 0.0), abs(v))
    worst = 0.0
    for i in range(n):
        la, lb = a[i], b[i]
        if la.startswith("#") or lb.startswith("#"):
            if la != lb:
                problems.append(f"line {i + 1}: comment differs:\n      new: {la}\n      old: {lb}")
            continue
        ta, tb = _split(la), _split(lb)
        if len(ta) != len(tb):
            problems.append(f"line {i + 1}: {len(ta)} vs {len(tb)} fields")
            continue
        for j, (x, y) in enumerate(zip(ta, tb)):
            vx, vy = _number(x), _number(y)
            if vx is None or vy is None:
                if x != y:
                    problems.append(f"line {i + 1}, field {j + 1}: {x!r} vs {y!r}")
                continue
            if vx == vy or (math.isnan(vx) and math.isnan(vy)):
                continue
            ref = max(abs(vx), abs(vy), SCALE_FLOOR * scale.get(j, 0.0))
            rel = abs(vx - vy) / ref if ref > 0 else math.inf
            # a declared difference column: also within ROUNDOFF of the size of what it differences
            allowed = max(rtol, ROUNDOFF * diff_scale[j] / ref) if j in diff_scale and ref > 0 else rtol
            worst = max(worst, rel / allowed * rtol)
            if not rel <= allowed:
                problems.append(
                    f"line {i + 1}, field {j + 1}: {x} (new) vs {y} (committed), rel. diff {rel:.2e}"
                    f" (allowed {allowed:.2e})"
                )
    if problems:
        problems.append(
            f"largest numeric relative difference {worst:.2e} (tolerance {rtol:g}; declared difference "
            "columns scaled to the same tolerance)"
        )
    return problems


def compare_file(new: pathlib.Path, old: pathlib.Path, rtol: float) -> list[str]:
    try:
        return compare_text_table(new, old, rtol)
    except UnicodeDecodeError:
        return [] if new.read_bytes() == old.read_bytes() else ["binary contents differ"]


def check(names: list[str], rtol: float) -> int:
    failures = 0
    with tempfile.TemporaryDirectory(prefix="cgcm-verification-") as tmp:
        tmp = pathlib.Path(tmp)
        for name in names:
            committed = files_below(DATA / name)
            fresh = run_generator(name, tmp)
            if fresh is None:
                if committed:
                    print(f"[{name}] FAIL: data/{name}/ is committed but its generator is missing")
                    failures += 1
                continue
            fresh_set = set(fresh)
            for rel in sorted(fresh_set - committed):
                print(f"[{name}] FAIL {rel}: regenerated but not committed (missing in data/{name}/)")
                failures += 1
            for rel in sorted(committed - fresh_set):
                print(f"[{name}] FAIL {rel}: committed but no longer generated (extra in data/{name}/)")
                failures += 1
            for rel in sorted(fresh_set & committed):
                problems = compare_file(tmp / name / rel, DATA / name / rel, rtol)
                if problems:
                    failures += 1
                    print(f"[{name}] FAIL {rel}:")
                    for p in problems[:MAX_REPORTED] + problems[-1:] * (len(problems) > MAX_REPORTED):
                        print(f"    {p}")
                else:
                    print(f"[{name}] ok   {rel}")
    if set(names) == set(GENERATORS):
        known = set(GENERATORS)
        for extra in sorted(p.name for p in DATA.iterdir() if p.is_dir()) if DATA.exists() else []:
            if extra not in known:
                print(f"FAIL data/{extra}/: no generator owns this folder")
                failures += 1
        for extra in sorted(p.name for p in DATA.iterdir() if p.is_file()) if DATA.exists() else []:
            print(f"FAIL data/{extra}: file outside any generator's folder")
            failures += 1
    if failures:
        print(f"check FAILED: {failures} file(s) differ, are missing or are extra")
        return 1
    print("check passed: regenerated reference data match the committed files")
    return 0


def write(names: list[str]) -> int:
    """Regenerate into a temporary folder, then replace data/<name>/ (so a failing generator leaves the
    committed data untouched and files a generator no longer writes do not linger)."""
    DATA.mkdir(parents=True, exist_ok=True)
    for name in names:
        with tempfile.TemporaryDirectory(prefix="cgcm-verification-") as tmp:
            tmp = pathlib.Path(tmp)
            if run_generator(name, tmp) is None:
                continue
            shutil.rmtree(DATA / name, ignore_errors=True)
            shutil.copytree(tmp / name, DATA / name)
            print(f"[{name}] written to {DATA / name}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument(
        "--check",
        action="store_true",
        help="regenerate into a temporary folder and compare with verification/data/",
    )
    parser.add_argument(
        "--only",
        action="append",
        metavar="NAME",
        help="run only this generator (data folder or module name; repeatable): "
        + ", ".join(f"{k} ({m})" for k, m in GENERATORS.items()),
    )
    parser.add_argument(
        "--rtol", type=float, default=DEFAULT_RTOL, help=f"relative tolerance of --check ({DEFAULT_RTOL:g})"
    )
    args = parser.parse_args(argv)
    names = select(args.only)
    return check(names, args.rtol) if args.check else write(names)


if __name__ == "__main__":
    sys.exit(main())
