"""The report's tables for readers: human numbers (``1.73M``, ``13.2 s``, ``90%``), algos ranked by median
wall-clock time to threshold, and a short table (the one the console prints) beside the full one.

The CSV files keep the raw numbers; these are only what people read.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pandas as pd

NA = "—"


def _missing(v: Any) -> bool:
    return v is None or (isinstance(v, (float, np.floating)) and math.isnan(v))


def human_count(v: Any) -> str:
    """Env steps for people: ``950``, ``160k``, ``1.73M``, ``2.1G`` (3 significant digits)."""
    if _missing(v):
        return NA
    v = float(v)
    for scale, suffix in ((1e9, "G"), (1e6, "M"), (1e3, "k")):
        if abs(v) >= scale:
            return f"{v / scale:.3g}{suffix}"
    return f"{v:.3g}"


def human_seconds(v: Any) -> str:
    """Seconds for people: ``0.52 s``, ``13.2 s``, ``142 s``, ``1,234 s``."""
    if _missing(v):
        return NA
    v = float(v)
    return f"{v:,.0f} s" if abs(v) >= 1000 else f"{v:.3g} s"


def human_fraction(v: Any) -> str:
    """A fraction as a percentage: ``0.9`` -> ``90%``."""
    return NA if _missing(v) else f"{100 * float(v):.0f}%"


def human_return(v: Any) -> str:
    """A return: ``-159``, ``-1,204``, ``12.5``, ``0.873``."""
    if _missing(v):
        return NA
    v = float(v)
    return f"{v:,.0f}" if abs(v) >= 100 else f"{v:.3g}"


def median_iqr(row: pd.Series, name: str, fmt: Any) -> str:
    """``"1.73M [1.2M-2.3M]"`` from ``{name}_median``, ``{name}_q25``, ``{name}_q75`` of a convergence row."""
    if _missing(row[f"{name}_median"]):
        return NA
    return f"{fmt(row[f'{name}_median'])} [{fmt(row[f'{name}_q25'])}-{fmt(row[f'{name}_q75'])}]"


def rank(conv: pd.DataFrame) -> pd.DataFrame:
    """The convergence table ranked: median seconds to threshold, then fraction converged (more first), then
    median steps; algos that never converged last. Adds a 1-based ``rank`` column.

    :param conv: the report's convergence table (one row per algo).
    """
    ranked = conv.assign(_neg_fraction=-conv["fraction_converged"])
    ranked = ranked.sort_values(["seconds_median", "_neg_fraction", "steps_median", "algo"], na_position="last")
    ranked = ranked.drop(columns="_neg_fraction").reset_index(drop=True)
    ranked.insert(0, "rank", np.arange(1, len(ranked) + 1))
    return ranked


def _converged(row: pd.Series) -> str:
    return f"{int(row['n_converged'])}/{int(row['n_seeds'])} ({human_fraction(row['fraction_converged'])})"


def short_table(conv: pd.DataFrame, agg: pd.DataFrame, threshold: float) -> pd.DataFrame:
    """What a reader needs first, one row per algo, ranked (:func:`rank`).

    :param conv: the convergence table.
    :param agg: rliable's table (``algo``, ``iqm``, ``iqm_ci_low``, ``iqm_ci_high``).
    :param threshold: the spec's threshold (named in the headers).
    """
    iqm = agg.set_index("algo")
    rows = []
    for _, row in rank(conv).iterrows():
        a = iqm.loc[row["algo"]] if row["algo"] in iqm.index else None
        final = NA
        if a is not None:
            final = f"{human_return(a['iqm'])} [{human_return(a['iqm_ci_low'])} to {human_return(a['iqm_ci_high'])}]"
        rows.append(
            {
                "rank": row["rank"],
                "algo": row["algo"],
                "seeds converged": _converged(row),
                f"env steps to {threshold:g}: median [IQR]": median_iqr(row, "steps", human_count),
                f"wall-clock to {threshold:g}: median [IQR]": median_iqr(row, "seconds", human_seconds),
                "final return: IQM [95% CI]": final,
            }
        )
    return pd.DataFrame(rows)


def full_table(conv: pd.DataFrame) -> pd.DataFrame:
    """Every column of the convergence table, ranked (:func:`rank`), in human numbers."""
    ranked = rank(conv)
    out = pd.DataFrame({"rank": ranked["rank"], "algo": ranked["algo"]})
    out["seeds converged"] = ranked.apply(_converged, axis=1)
    for name, fmt, unit in (("steps", human_count, "env steps"), ("seconds", human_seconds, "wall-clock")):
        out[f"{unit}: median"] = ranked[f"{name}_median"].map(fmt)
        for title, low, high in (("IQR", "q25", "q75"), ("95% CI of median", "median_ci_low", "median_ci_high")):
            out[f"{unit}: {title}"] = [
                NA if _missing(lo) else f"{fmt(lo)}-{fmt(hi)}"
                for lo, hi in zip(ranked[f"{name}_{low}"], ranked[f"{name}_{high}"])
            ]
    return out


def _probability(v: Any) -> str:
    return NA if _missing(v) else f"{float(v):.2f}"


#: column-name patterns of the report's tables -> formatter, first match wins
FORMATS: tuple[tuple[str, Any], ...] = (
    ("fraction", human_fraction),
    ("seconds", human_seconds),
    ("step", human_count),
    ("p_x_better", _probability),
    ("ci_", _probability),
)


def humanize(df: pd.DataFrame, returns: tuple[str, ...] = ("reward", "iqm", "mean", "median")) -> pd.DataFrame:
    """The float columns of a report table in human numbers, chosen by column name (:data:`FORMATS`; columns
    named like ``returns`` are returns, except probabilities). Other columns are kept as text.

    :param df: a table of the report (rliable's, probability of improvement, per seed).
    :param returns: name fragments of return columns.
    """
    out = df.astype(object).copy()
    probabilities = "p_x_better" in df.columns
    for col in df.columns:
        if pd.api.types.is_integer_dtype(df[col]) and "step" in col:
            out[col] = df[col].map(human_count)
        if not pd.api.types.is_float_dtype(df[col]):
            continue
        fmt = next((f for key, f in FORMATS if key in col), None)
        if any(key in col for key in returns) and not probabilities:
            fmt = human_return
        out[col] = df[col].map(fmt or human_return)
    return out


def markdown(df: pd.DataFrame, compact: bool = False) -> str:
    """A GitHub Markdown table of already formatted cells (pandas' ``to_markdown``, i.e. tabulate): the one
    Markdown writer of ``report`` and ``reproduce``.

    :param df: the table (cells as they are to be printed)
    :param compact: without tabulate's alignment padding (``| a | b |`` and ``|---|---|``: the same table to a
        Markdown renderer, and stable diffs when one value widens a column)
    """
    text = df.to_markdown(index=False, disable_numparse=True)
    if not compact:
        return text
    lines = []
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        rule = all(c and set(c) <= set("-:") for c in cells)
        lines.append("|" + "|".join(["---"] * len(cells)) + "|" if rule else "| " + " | ".join(cells) + " |")
    return "\n".join(lines)
