"""The explorer's matplotlib figure, built once and updated in place (live UI and static default)."""
from __future__ import annotations

import io

from matplotlib.figure import Figure

from ..data import SEASON_DAYS
from ..scenarios import SPIKE_DAY
from ..simulate import Result


class ExplorerFigure:
    """Weight against reference, feeding and fish alive, built once and updated in place.

    ``update(results)`` (a Result or dict label -> Result) moves the lines' data; lines are
    only created for labels beyond those already drawn, and the legend lists only the
    labels drawn. ``png()`` renders the current state. A plain ``matplotlib.figure.Figure``:
    pyplot never shows or keeps it, so the live explorer needs no ipympl.

    Examples
    --------
    >>> import numpy as np
    >>> from fishlib.explorer import explore
    >>> fig = ExplorerFigure()
    >>> fig.update({"Bang-bang": explore("Bang-bang")}, title="Case 3", spike_day=75)
    ExplorerFigure(1 controller slots)
    >>> line = fig.slots[0][2]  # the fish-alive panel of the first controller
    >>> alive = np.asarray(line.get_ydata())
    >>> int(alive[0]), int(alive[-1])  # the spike kills one of 10
    (10, 9)
    """

    def __init__(self, dpi: int = 80):
        self.figure = Figure(figsize=(11, 3.3), dpi=dpi)
        ax = self.figure.subplots(1, 3, gridspec_kw={"width_ratios": [1.4, 1, 1]})
        self.ax_w, self.ax_f, self.ax_n = ax
        self.ref_line, = self.ax_w.plot([], [], "k--", lw=1.5, label="Experimental (reference)")
        self.spike_lines = [a.axvline(SPIKE_DAY, color="0.6", ls=":", lw=1) for a in ax]
        self.slots: list[tuple] = []
        self.ax_w.set(xlabel="Culture period [day]", ylabel="Individual weight [g/fish]")
        self.ax_f.set(xlabel="Culture period [day]", ylabel="Relative feeding", ylim=(0, 1.05))
        self.ax_n.set(xlabel="Culture period [day]", ylabel="Fish alive")
        for a in ax:
            a.set_xlim(0, SEASON_DAYS + 1)
        self.figure.suptitle(" ", fontsize=10)
        self.figure.tight_layout()  # once: the layout does not change with the data

    def _slot(self, k: int):
        while len(self.slots) <= k:
            color = f"C{len(self.slots)}"
            self.slots.append((self.ax_w.plot([], [], color=color)[0],
                               self.ax_f.plot([], [], color=color, lw=1, drawstyle="steps-post")[0],
                               self.ax_n.plot([], [], color=color, lw=1.5, drawstyle="steps-post")[0]))
        return self.slots[k]

    def update(self, results, title: str | None = None, spike_day: int | None = None) -> "ExplorerFigure":
        """Draw ``results``; a dotted line marks ``spike_day`` (None: no spike)."""
        if isinstance(results, Result):
            results = {results.controller: results}
        if not results:
            raise ValueError("results must hold at least one Result")
        t0 = next(iter(results.values())).trajectory
        self.ref_line.set_data(t0.day, t0.reference_g)
        ymax, nmax = float(t0.reference_g.max()), 1
        for k, (label, r) in enumerate(results.items()):
            t = r.trajectory
            lw, lf, ln = self._slot(k)
            for line in (lw, lf, ln):
                line.set_visible(True)
            lw.set_data(t.day, t.weight_g)
            lw.set_label(label)
            lf.set_data(t.day, t.f)
            ln.set_data(t.day, t.alive)
            ymax = max(ymax, float(t.weight_g.max()))
            nmax = max(nmax, int(r.summary["n_fish"]))
        for slot in self.slots[len(results):]:
            for line in slot:
                line.set_visible(False)
                line.set_label("_hidden")
        for line in self.spike_lines:
            line.set_visible(spike_day is not None)
            if spike_day is not None:
                line.set_xdata([spike_day, spike_day])
        self.ax_w.set_ylim(0, 1.05 * ymax)
        self.ax_n.set_ylim(0, 1.05 * nmax)
        self.ax_w.legend(fontsize=8, loc="upper left")
        self.figure.suptitle(title or " ", fontsize=10)
        return self

    def png(self) -> bytes:
        buf = io.BytesIO()
        self.figure.savefig(buf, format="png")
        return buf.getvalue()

    def _repr_png_(self) -> bytes:  # a notebook cell can show the figure itself
        return self.png()

    def __repr__(self) -> str:
        return f"ExplorerFigure({len(self.slots)} controller slots)"
