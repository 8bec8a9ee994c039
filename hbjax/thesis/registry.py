"""The reproduction registry: claims, studies, the on-disk cache and the report (no numerics here).

A :class:`Study` is one figure of the thesis (or one group of statements without a figure): a function
``compute(small) -> (tables, claims)`` that returns its data as named tables of 1-D arrays and its
quantitative statements as :class:`Claim` objects, and a function ``draw(tables) -> Figure``. :func:`run`
computes what is not cached yet (``DIR/cache/KEY-{full,small}.npz`` + ``.json``), writes one PNG and one CSV
per table, and :func:`write_report` writes ``DIR/report.md``: one table of every claim, then one section per
figure with the thesis's caption.

Each claim carries two comparisons:

* **check**: our number against an independent computation of the same quantity (a closed form, a time
  integration, a refined solve), within ``check_tol`` (relative unless ``check_abs``) — a regression test;
* **thesis**: our number against the thesis's words, read as ``ours ≈ thesis ± thesis_tol`` (the precision of
  the statement, e.g. "≃ 3" ± 0.5), ``ours < thesis`` or ``ours > thesis``; the verdict says by how much it
  misses when it does.
"""

from __future__ import annotations

import csv
import json
import math
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

__all__ = ["Claim", "Comparison", "Study", "STUDIES", "compare", "register", "select", "run", "write_report",
           "CACHE_FORMAT", "figure", "style"]

#: bumped when the cache layout changes (every cached study of an older format is then recomputed; an entry of a
#: newer format is refused)
CACHE_FORMAT = 1


@dataclass
class Claim:
    """One quantitative statement of the thesis, our number for it and its independent check.

    ``where``: thesis section/figure; ``words``: the thesis's words; ``quantity``: what we computed (units);
    ``ours``: our number; ``thesis`` / ``relation`` / ``thesis_tol``: the statement as a number (``None`` when
    it has none: "not checkable"); ``check`` / ``check_how`` / ``check_tol`` / ``check_abs``: the independent
    value, how it was obtained and the tolerance of ``ours`` against it (``None``: no independent check).
    """

    key: str
    where: str
    words: str
    quantity: str
    ours: float
    thesis: float | None = None
    relation: str = "≈"
    thesis_tol: float = 0.0
    check: float | None = None
    check_how: str = ""
    check_tol: float = 5e-3
    check_abs: bool = False
    note: str = ""

    def __post_init__(self):
        if self.relation not in ("≈", "<", ">"):
            raise ValueError(f"relation: must be one of ≈ < >, got {self.relation!r}")
        self.ours = float(self.ours)
        self.thesis = None if self.thesis is None else float(self.thesis)
        self.check = None if self.check is None else float(self.check)

    @property
    def check_error(self) -> float | None:
        """|ours - check| (absolute with ``check_abs``, else relative to |check|)."""
        if self.check is None:
            return None
        d = abs(self.ours - self.check)
        return d if self.check_abs else d / max(abs(self.check), 1e-300)

    @property
    def check_ok(self) -> bool | None:
        e = self.check_error
        return None if e is None else bool(np.isfinite(e) and e <= self.check_tol)

    @property
    def thesis_ok(self) -> bool | None:
        if self.thesis is None or not np.isfinite(self.ours):
            return None
        if self.relation == "<":
            return self.ours < self.thesis
        if self.relation == ">":
            return self.ours > self.thesis
        return abs(self.ours - self.thesis) <= self.thesis_tol

    @property
    def verdict(self) -> str:
        """The comparison with the thesis in words."""
        ok = self.thesis_ok
        if ok is None:
            return "not checkable (no number in the thesis)" if self.thesis is None else "no value computed"
        stated = (f"≈ {self.thesis:g} ± {self.thesis_tol:g}" if self.relation == "≈"
                  else f"{self.relation} {self.thesis:g}")
        if ok:
            return f"agrees ({stated})"
        miss = self.ours - self.thesis
        rel = f", {100 * miss / abs(self.thesis):+.2g} %" if self.thesis and self.relation == "≈" else ""
        return f"refuted: thesis {stated}, ours off by {miss:+.3g}{rel}"

    @property
    def check_text(self) -> str:
        if self.check is None:
            return self.check_how or "—"
        e = self.check_error
        unit = "" if self.check_abs else " (rel.)"
        mark = "✓" if self.check_ok else "✗"
        return f"{_fmt(self.check)} by {self.check_how}: Δ = {e:.1e}{unit} ≤ {self.check_tol:g} {mark}" if self.check_ok \
            else f"{_fmt(self.check)} by {self.check_how}: Δ = {e:.1e}{unit} > {self.check_tol:g} {mark}"

    def to_json(self) -> dict:
        return asdict(self)


def _fmt(x: float | None) -> str:
    if x is None:
        return "—"
    if not np.isfinite(x):
        return str(x)
    if x != 0 and (abs(x) < 1e-3 or abs(x) >= 1e5):
        return f"{x:.3e}"
    return f"{x:.6g}"


@dataclass(frozen=True)
class Study:
    """One figure (or group of statements) of the thesis: ``compute(small) -> (tables, claims)``,
    ``draw(tables) -> matplotlib Figure`` (or ``None``), the thesis's caption, a version for the cache."""

    key: str
    chapter: int
    title: str
    caption: str
    compute: Callable
    draw: Callable | None = None
    version: int = 1
    drawn_in_thesis: bool = True
    remark: str = ""


#: every registered study, in report order
STUDIES: list[Study] = []


def register(key: str, chapter: int, title: str, caption: str, *, draw: Callable | None = None, version: int = 1,
             drawn_in_thesis: bool = True, remark: str = ""):
    """Decorator: register ``compute(small) -> (tables, claims)`` as a :class:`Study`."""

    def deco(fn):
        if any(s.key == key for s in STUDIES):
            raise ValueError(f"key: study {key!r} registered twice")
        STUDIES.append(Study(key, chapter, title, caption, fn, draw, version, drawn_in_thesis, remark))
        return fn

    return deco


def select(chapters=None, keys=None) -> list[Study]:
    """The registered studies of ``chapters`` (ints 7, 8, 9; None: all), optionally only ``keys``."""
    out = [s for s in STUDIES if chapters is None or s.chapter in set(chapters)]
    if keys:
        unknown = set(keys) - {s.key for s in STUDIES}
        if unknown:
            raise ValueError(f"--only: unknown study {sorted(unknown)}; known: {[s.key for s in STUDIES]}")
        out = [s for s in out if s.key in set(keys)]
    return out


# ------------------------------------------------------------------------------------------------ cache


def _paths(cache: Path, study: Study, small: bool):
    stem = f"{study.key}-{'small' if small else 'full'}"  # keys hold dots (fig8.7): no with_suffix
    return cache / (stem + ".npz"), cache / (stem + ".json")


def _save(cache: Path, study: Study, small: bool, tables: dict, claims: list[Claim], seconds: float) -> None:
    npz, js = _paths(cache, study, small)
    flat = {f"{t}/{c}": np.asarray(v) for t, cols in tables.items() for c, v in cols.items()}
    np.savez(npz, **flat)
    meta = {"format": CACHE_FORMAT, "version": study.version, "small": small, "seconds": seconds,
            "tables": {t: list(cols) for t, cols in tables.items()}, "claims": [c.to_json() for c in claims]}
    js.write_text(json.dumps(meta, indent=1, default=float))  # json last: its presence marks a complete entry


def _load(cache: Path, study: Study, small: bool):
    npz, js = _paths(cache, study, small)
    if not (npz.exists() and js.exists()):
        return None
    meta = json.loads(js.read_text())
    fmt = meta.get("format")
    if isinstance(fmt, int) and fmt > CACHE_FORMAT:  # a newer hbjax's entry: neither misread nor overwritten
        raise ValueError(f"cache: {js} has cache format {fmt} (a newer hbjax wrote it); this hbjax reads format "
                         f"{CACHE_FORMAT}: upgrade hbjax, or give another --out")
    if fmt != CACHE_FORMAT or meta.get("version") != study.version:  # older layout or study: recomputed
        return None
    with np.load(npz) as z:
        tables = {t: {c: z[f"{t}/{c}"] for c in cols} for t, cols in meta["tables"].items()}
    return tables, [Claim(**c) for c in meta["claims"]], float(meta["seconds"])


# ------------------------------------------------------------------------------------------------ run


@dataclass
class Outcome:
    """A study's result in a run: its tables and claims, the compute time, whether it came from the cache."""

    study: Study
    tables: dict
    claims: list
    seconds: float
    cached: bool
    error: str = ""
    files: list = field(default_factory=list)
    png: str = ""


def _write_csv(path: Path, cols: dict) -> None:
    arrays = {c: np.atleast_1d(np.asarray(v)) for c, v in cols.items()}
    n = max(a.shape[0] for a in arrays.values())
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(list(arrays))
        for i in range(n):
            w.writerow([_cell(a, i) for a in arrays.values()])


def _cell(a, i):
    if i >= a.shape[0]:
        return ""
    x = a[i]
    if np.ndim(x):
        return " ".join(f"{float(y):.10g}" for y in np.ravel(x))
    if isinstance(x, (np.integer, int, np.bool_)):
        return str(int(x))
    return f"{float(x):.10g}"


def run(studies, out, *, small: bool = False, force: bool = False, progress=print) -> list[Outcome]:
    """Compute (or load from ``out/cache``) every study, write its PNG and CSVs into ``out``; returns the outcomes.

    ``progress(line)`` gets one line when each study starts and ends (time, claims checked)."""
    out = Path(out)
    cache = out / "cache"
    cache.mkdir(parents=True, exist_ok=True)
    outcomes = []
    for i, s in enumerate(studies, 1):
        tag = f"[{i}/{len(studies)}] {s.key}"
        hit = None if force else _load(cache, s, small)
        if hit is not None:
            tables, claims, sec = hit
            progress(f"{tag}: cached ({sec:.1f} s when computed)")
        else:
            progress(f"{tag}: computing ({s.title}) ...")
            t0 = time.perf_counter()
            try:
                tables, claims = s.compute(small)
            except Exception as err:  # one broken study must not lose the others: reported, not cached
                sec = time.perf_counter() - t0
                progress(f"{tag}: FAILED after {sec:.1f} s: {type(err).__name__}: {err}")
                outcomes.append(Outcome(s, {}, [], sec, False, error=f"{type(err).__name__}: {err}"))
                continue
            sec = time.perf_counter() - t0
            _save(cache, s, small, tables, claims, sec)
        o = Outcome(s, tables, claims, sec, hit is not None)
        for name, cols in tables.items():
            p = out / f"{s.key}-{name}.csv"
            _write_csv(p, cols)
            o.files.append(p.name)
        if s.draw is not None:
            fig = s.draw(tables)
            p = out / f"{s.key}.png"
            fig.savefig(p, dpi=110, bbox_inches="tight")
            o.png = p.name
        bad = [c.key for c in claims if c.check_ok is False]
        agree = sum(c.thesis_ok is True for c in claims)
        progress(f"{tag}: done in {sec:.1f} s: {len(claims)} claims, {agree} agree with the thesis, "
                 f"independent checks {'all pass' if not bad else 'FAIL: ' + ', '.join(bad)}")
        outcomes.append(o)
    return outcomes


def _md(s: str) -> str:
    return str(s).replace("|", "\\|").replace("\n", " ")


def write_report(outcomes, out, *, small: bool, seconds: float | None = None, header: str = "") -> Path:
    """``out/report.md``: the table of every claim, then one section per study (figure, caption, files)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    lines = ["# The thesis reproduced: chapters 7–9", "",
             "Written by `hbjax reproduce` (`hbjax.studies.reproduction`). Each row is one quantitative statement of "
             "the thesis (chapters 7–9 of `thesis-part2`): its words and place, the quantity we computed, **our "
             "number**, an **independent check** of that number (a closed form, a time integration or a refined "
             "solve; Δ is the relative difference unless stated, against the tolerance the tests assert), and the "
             "**verdict** against the thesis's words, read as ≈ its number ± the precision of the statement "
             "(\"≃ 3\": ± 0.5, \"about 0.25\": ± 10 %) or as the inequality it states. \"not checkable\": "
             "the statement has no number (our own exactness checks are listed the same way).", ""]
    if header:
        lines += [header, ""]
    lines += [f"Settings: **{'small (CI)' if small else 'full'}**."
              + (f" Wall time of this run: {seconds:.0f} s; compute time of the studies (when computed): "
                 f"{sum(o.seconds for o in outcomes):.0f} s." if seconds is not None else ""), ""]
    claims = [(o, c) for o in outcomes for c in o.claims]
    n_check = sum(c.check is not None for _, c in claims)
    lines += [f"{len(claims)} statements; {n_check} with an independent check "
              f"({sum(c.check_ok is True for _, c in claims)} pass); against the thesis: "
              f"{sum(c.thesis_ok is True for _, c in claims)} agree, {sum(c.thesis_ok is False for _, c in claims)} "
              f"refuted, {sum(c.thesis_ok is None for _, c in claims)} not checkable.", "",
              "## Every quantitative statement", "",
              "| # | thesis (where) | thesis's words | quantity | ours | independent check | verdict |",
              "|---|---|---|---|---|---|---|"]
    for k, (o, c) in enumerate(claims, 1):
        lines.append(f"| {k} | [{_md(c.where)}](#{o.study.key}) | {_md(c.words)} | {_md(c.quantity)} | "
                     f"{_fmt(c.ours)} | {_md(c.check_text)} | {_md(c.verdict)} |")
    for ch in sorted({o.study.chapter for o in outcomes}):
        lines += ["", f"## Chapter {ch}", ""]
        for o in (o for o in outcomes if o.study.chapter == ch):
            s = o.study
            lines += [f"### {s.title} {{#{s.key}}}", ""]
            lines += [f"> *Thesis:* {s.caption}" if s.drawn_in_thesis else
                      f"> *Not drawn in the thesis; its words:* {s.caption}", ""]
            if s.remark:
                lines += [f"**Remark.** {s.remark}", ""]
            if o.error:
                lines += [f"**Failed:** `{_md(o.error)}` (rerun `hbjax reproduce --only {s.key}`)", ""]
            if o.png:
                lines += [f"![{_md(s.title)}]({o.png})", ""]
            for c in o.claims:
                lines.append(f"- **{_md(c.quantity)}** = {_fmt(c.ours)}; {_md(c.verdict)}; check: {_md(c.check_text)}"
                             + (f". {_md(c.note)}" if c.note else ""))
            lines += ["", "Data: " + ", ".join(f"[{f}]({f})" for f in o.files)
                      + f" ({'cached, ' if o.cached else ''}{o.seconds:.1f} s).", ""]
    p = out / "report.md"
    p.write_text("\n".join(lines) + "\n")
    return p


@dataclass
class Comparison:
    """A run's claims against a reference run's (:func:`compare`): ``missing`` rows of the reference the run lacks,
    ``extra`` rows it has beyond them (rows: claim keys when both runs are full; thesis statements, i.e. distinct
    (where, words), for a small run, whose per-state rows differ), ``differ`` ``(key, ours, reference, relative
    difference)`` of the numbers outside the tolerance (full runs only), ``worst`` the largest relative difference."""

    reference: str
    rows: int
    missing: list
    extra: list
    differ: list
    worst: float
    numbers: bool

    @property
    def ok(self) -> bool:
        return not self.missing and not self.differ

    def summary(self) -> str:
        what = (f"numbers within {self.worst:.1e} (relative) of it" if self.numbers and not self.differ else
                f"{len(self.differ)} numbers differ: " + ", ".join(f"{k} ({r:.1e})" for k, _, _, r in self.differ[:5])
                if self.numbers else "the numbers are not compared (other settings)")
        unit = "rows" if self.numbers else "thesis statements"
        rows = (f"every one of its {self.rows} {unit} present" if not self.missing else
                f"{len(self.missing)} of its {self.rows} {unit} missing: " + ", ".join(self.missing[:8]))
        return (f"Against the run in `{self.reference}`: {rows}" + (f", {len(self.extra)} new" if self.extra else "")
                + f"; {what}.")


def compare(outcomes, reference, *, small: bool, rtol: float = 1e-6, atol: float = 1e-12) -> Comparison:
    """The claims of ``outcomes`` (a run at ``small`` or full settings) against the full run stored in
    ``reference`` (its ``cache/*-full.json``), for the studies the run covers. A full run must have every claim
    key of the reference, and every number must agree to ``|a - b| ≤ rtol·max(|a|, |b|) + atol`` (a fresh full
    run against the committed one); a small run must cover every thesis statement (where, words) of the
    reference (its per-state rows, e.g. one per settled state of the twelve steps, differ with the size)."""
    def row(c) -> str:
        return c["key"] if not small else f"{c['where']}: {c['words']}"

    ref = {}
    for o in outcomes:
        js = Path(reference) / "cache" / f"{o.study.key}-full.json"
        if js.exists():
            ref.update({row(c): float(c["ours"]) for c in json.loads(js.read_text())["claims"]})
        else:
            ref[f"({o.study.key}: no reference)"] = math.nan
    ours = {row(c.to_json()): c.ours for o in outcomes for c in o.claims}
    differ, worst = [], 0.0
    if not small:
        for k in sorted(set(ref) & set(ours)):
            a, b = ours[k], ref[k]
            d = abs(a - b)
            rel = d / max(abs(a), abs(b)) if d else 0.0
            if not (d <= rtol * max(abs(a), abs(b)) + atol or (math.isnan(a) and math.isnan(b))):
                differ.append((k, a, b, rel))
            elif d > atol:
                worst = max(worst, rel)
    return Comparison(str(reference), len(ref), sorted(set(ref) - set(ours)), sorted(set(ours) - set(ref)), differ,
                      worst, not small)


def finite_or_nan(x) -> float:
    """float(x), NaN for None/inf (claims must hold plain floats)."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        return math.nan
    return v if math.isfinite(v) else math.nan


def figure(ncols: int = 1, nrows: int = 1, w: float = 6.4, h: float = 4.2):
    """A bare matplotlib Figure (Agg, no pyplot state) and its axes, flattened: the studies' ``draw`` functions."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w * ncols, h * nrows))
    return fig, fig.subplots(nrows, ncols, squeeze=False).ravel()


def style(ax, xlabel: str, ylabel: str, title: str | None = None, *, logx: bool = False, logy: bool = False,
          legend: bool = True, fontsize: float | None = None) -> None:
    """Labels, scales, legend and grid of one panel of a report figure."""
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if legend:
        ax.legend(fontsize=fontsize)
    ax.grid(alpha=0.3)
