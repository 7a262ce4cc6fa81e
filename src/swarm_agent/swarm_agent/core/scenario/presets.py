"""Named fields and graphs of the thesis, for ``field.preset`` and ``graph.preset``."""

from __future__ import annotations

from swarm_agent.core import graph

# Field presets of the thesis (READING_NOTES.md): (amplitude, centre, sigma) per Gaussian.
FIELD_PRESETS: dict[str, tuple[tuple[float, tuple[float, float], tuple[float, float]], ...]] = {
    # eq. (1.8), used in Chs. 4, 5 and 7: A0 = 3, source at (40, 80).
    "thesis_eq_1_8": ((3.0, (40.0, 80.0), (30.0, 75.0)), (3.0, (40.0, 80.0), (80.0, 25.0))),
    # Sec. 2.3: one circular Gaussian, A = 10, sigma = 20, source at (60, 60).
    "thesis_ch2": ((10.0, (60.0, 60.0), (20.0, 20.0)),),
    # Sec. 6.5 (centred at r_s, see the erratum): A0 = 0.5, source at (70, 70).
    "thesis_ch6": ((0.5, (70.0, 70.0), (30.0, 75.0)), (0.5, (70.0, 70.0), (80.0, 25.0))),
}
GRAPH_PRESETS = {"thesis_fig_1_4": graph.THESIS_FIG_1_4_EDGES}
