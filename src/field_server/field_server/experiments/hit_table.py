"""Measured hit tables for infotaxis: ``scripts/measure_hit_tables.sh [--classes C1,C2] [--out FILE]``
(docs/beyond.md, section 15). Takes two to three minutes per class.

No encounter-rate model fits the intermittent plume near its source (docs/beyond.md, section 14: its hits peak
at the source itself, 0.56 of the periods, where the fitted model gives at most 0.22). A table measures the
likelihood instead: per plume class, on the calibration seeds (field_server.experiments.hit_model.SEEDS, which
the benchmark does not fly), the share of 1-s periods with a detection at each offset of a grid of fixed MOX
sensors from 6 m upwind to 40 m downwind of the source and 12 m to either side, finer near the source; the two
sides averaged (the plume is symmetric about its mean wind). FILE gets, as YAML, the tables in the form a
scenario's ``infotaxis.alternative_models`` reads them (core.infotaxis.table_hit_rates), and FILE.png the tables
beside the encounter rates fitted to the same classes.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import yaml

from field_server.experiments.hit_model import DURATION_S, SEEDS, class_options, measured_hits, predicted
from field_server.experiments.plume_searchers import CALIBRATED_SWARM, INFOTAXIS_SWARM
from field_server.plotting import plt
from swarm_agent.core.scenario.gas_schema import HitTable

TABLE_ALONG_M = (-6.0, -4.0, -3.0, -2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0, 5.0, 7.5, 10.0, 15.0, 20.0, 30.0, 40.0)
TABLE_ACROSS_M = tuple(float(y) for y in range(0, 13))  # measured on both sides, -12 to 12 m


def measured_table(kind: str, duration_s: float = DURATION_S) -> HitTable:
    """One class's table: P(hit) per period of infotaxis' decision_s at each (along, across) offset."""
    across_both = np.array([-y for y in TABLE_ACROSS_M[:0:-1]] + list(TABLE_ACROSS_M))
    xs, ys = np.meshgrid(TABLE_ALONG_M, across_both, indexing="ij")
    sensors = np.stack([xs.ravel(), ys.ravel()], axis=1)
    runs = [measured_hits(kind, seed, INFOTAXIS_SWARM.decision_s, duration_s, sensors) for seed in SEEDS]
    share = (np.sum([h for h, _ in runs], axis=0) / sum(n for _, n in runs)).reshape(xs.shape)
    middle = len(TABLE_ACROSS_M) - 1  # the column across = 0
    folded = 0.5 * (share[:, middle:] + share[:, middle::-1])
    probability = tuple(tuple(round(float(p), 4) for p in row) for row in folded)
    return HitTable(TABLE_ALONG_M, TABLE_ACROSS_M, probability, INFOTAXIS_SWARM.decision_s)


def as_yaml(tables: dict[str, HitTable]) -> str:
    """The tables as a YAML list of alternative_models entries, each after a comment naming its class."""
    lines = [f"# hit tables measured by field_server.experiments.hit_table on seeds {', '.join(map(str, SEEDS))}"]
    for kind, table in tables.items():
        entry = {
            "along_m": list(table.along_m),
            "across_m": list(table.across_m),
            "period_s": table.period_s,
            "probability": [list(row) for row in table.probability],
        }
        lines += [f"# {kind}", yaml.safe_dump([entry], default_flow_style=None, width=200).rstrip()]
    return "\n".join(lines) + "\n"


def plot_tables(tables: dict[str, HitTable], path: Path) -> None:
    """Per class: the table on the wind's axis and across it 2 m and 10 m downwind (dots), beside the encounter
    rate fitted to the class (field_server.experiments.hit_model; lines)."""
    fig, axes = plt.subplots(1, len(tables), figsize=(4.2 * len(tables), 3.6), squeeze=False)
    for ax, (kind, table) in zip(axes[0], tables.items(), strict=True):
        p = np.array(table.probability)
        along, across = np.array(table.along_m), np.array(table.across_m)
        fine = np.linspace(along[0], along[-1], 300)
        fitted = CALIBRATED_SWARM[kind]
        ax.plot(along, p[:, 0], "ko", ms=4, label="measured, on the axis")
        ax.plot(fine, predicted(fitted, np.column_stack([fine, np.zeros_like(fine)])), "k-", lw=1, label="fitted, on the axis")
        for x, colour in ((2.0, "tab:red"), (10.0, "tab:blue")):
            row = int(np.flatnonzero(along == x)[0])
            ax.plot(across, p[row], "o", color=colour, ms=3, label=f"measured, {x:g} m downwind, across [m]")
            ax.plot(across, predicted(fitted, np.column_stack([np.full_like(across, x), across])), "-", color=colour, lw=1)
        ax.set(xlabel="offset from the source [m]", ylabel="P(hit) per period", ylim=(0, 1.02), title=kind)
        ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    options = class_options("measure_hit_tables.sh", __doc__ or "", Path("runs/hit_tables.yaml"), argv)
    if options is None:
        return 2
    out, kinds = options
    tables = {kind: measured_table(kind) for kind in kinds}
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(as_yaml(tables))
    plot_tables(tables, out.with_suffix(".png"))
    for kind, table in tables.items():
        axis = np.array(table.probability)[:, 0]
        on_axis = zip(table.along_m, axis, strict=True)
        shown = ", ".join(f"{x:g} m {p:.2f}" for x, p in on_axis if x in (-2.0, 0.0, 2.0, 5.0, 10.0, 20.0, 40.0))
        print(f"{kind}: P(hit) on the axis: {shown}")
    print(f"wrote {out} and {out.with_suffix('.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
