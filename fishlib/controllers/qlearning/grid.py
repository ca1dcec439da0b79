"""The Q-table's discretisation of the morning: error cell, population cell, time block.
"""
from __future__ import annotations

import numpy as np

from ...checks import (
    check_choice,
    check_increasing,
    check_int,
    check_real,
)


def _numbers(name: str, value, lo: float = -np.inf, hi: float = np.inf) -> None:
    """Refuse ``value`` unless it is a finite number or a non-empty numeric array of them in [lo, hi]."""
    arr = None if isinstance(value, (str, bytes)) else np.asarray(value)
    ok = arr is not None and arr.dtype.kind in "iuf" and arr.size > 0
    if not (ok and np.isfinite(arr).all() and (arr >= lo).all() and (arr <= hi).all()):
        raise ValueError(f"{name} must be a finite number in [{lo:g}, {hi:g}] (or a non-empty array of them), "
                         f"got {value!r:.80}")


GRIDS = ("uniform", "variable")


#: Fractions of fish alive that separate the population cells: < 0.5, [0.5, 0.95), >= 0.95.
POP_EDGES = (0.5, 0.95)


class Grid:
    """The discretisation: (error cell, population cell, time cell) -> one state index.

    ``error_edges`` are the interior edges of the error cells (``n_error - 1`` of them),
    ``time_edges`` those of the time blocks, in 0-based day indices of a ``n_days`` season.
    Empty ``pop_edges`` give one population cell (the alive fraction is not part of the state).

    Parameters
    ----------
    n_error : int
        Error cells (>= 2).
    error_range : float
        The cells cover e in [-error_range, error_range], in (0, 10].
    kind : str
        ``"variable"`` or ``"uniform"``.
    power : float
        Power of the variable grid, in [1, 10].
    n_time : int
        Time blocks, in [1, n_days].
    n_days : int
        Days of the season (>= 1).
    pop_edges : sequence of float
        Interior edges of the population cells, increasing in (0, 1]; empty: one cell.

    Examples
    --------
    >>> g = Grid()
    >>> g.shape, g.n_states
    ((30, 3, 1), 90)
    >>> int(g.index(0.0, 1.0, 0))  # no error, every fish alive
    47
    """

    def __init__(self, n_error: int = 30, error_range: float = 0.8, kind: str = "variable", power: float = 2.0,
                 n_time: int = 1, n_days: int = 336, pop_edges=POP_EDGES):
        self.n_error = check_int("n_error", n_error, 2)
        self.error_range = check_real("error_range", error_range, 0.0, 10.0, lo_open=True)
        self.kind = check_choice("kind", kind, GRIDS)
        self.power = check_real("power", power, 1.0, 10.0)
        self.n_time = check_int("n_time", n_time, 1)
        self.n_days = check_int("n_days", n_days, 1)
        if self.n_time > self.n_days:
            raise ValueError(f"n_time must be in [1, n_days={self.n_days}], got {n_time!r}")
        if isinstance(pop_edges, (str, bytes)) or np.asarray(pop_edges).dtype.kind not in "iuf":
            raise ValueError(f"pop_edges must be a strictly increasing sequence of numbers in (0, 1], got {pop_edges!r}")
        self.pop_edges = pe = check_increasing("pop_edges", pop_edges, 0.0, 1.0, min_size=0, lo_open=True)
        u = np.linspace(-1.0, 1.0, self.n_error + 1)
        if kind == "variable":
            u = np.sign(u) * np.abs(u) ** self.power
        self.error_bounds = self.error_range * u        #: all n_error + 1 cell bounds
        self.error_edges = self.error_bounds[1:-1]
        self.time_edges = np.linspace(0, self.n_days, self.n_time + 1)[1:-1]
        self.n_pop = pe.size + 1
        self.shape = (self.n_error, self.n_pop, self.n_time)
        self.n_states = int(np.prod(self.shape))

    def index(self, error, alive_fraction, day_index):
        """Flat state index (numpy arrays or scalars): error, fraction alive, 0-based day.

        ``error`` is any finite relative error (beyond ``+-error_range`` it falls into the
        end cells), ``alive_fraction`` a fraction in [0, 1] and ``day_index`` an integer in
        [0, n_days - 1]; anything else raises ValueError naming the argument.

        Parameters
        ----------
        error : float or array
            Relative tracking error e (finite).
        alive_fraction : float or array
            Fraction of the fish alive, in [0, 1].
        day_index : int or array of int
            0-based day, in [0, n_days - 1].

        Examples
        --------
        >>> g = Grid()
        >>> g.index(np.array([-0.01, 0.0, 0.01]), 1.0, 0).tolist()
        [41, 47, 50]
        """
        _numbers("error", error)
        _numbers("alive_fraction", alive_fraction, 0.0, 1.0)
        day = np.asarray(day_index)
        if day.dtype.kind not in "iu" or day.size == 0 or day.min() < 0 or day.max() >= self.n_days:
            raise ValueError(f"day_index must be an integer in [0, {self.n_days - 1}] (or an array of them), "
                             f"got {day_index!r:.80}")
        return self._index(error, alive_fraction, day_index)

    def _index(self, error, alive_fraction, day_index):   # the trainer's and the controller's: unchecked
        ie = np.searchsorted(self.error_edges, error, side="right")
        ip = np.searchsorted(self.pop_edges, alive_fraction, side="right")
        it = np.searchsorted(self.time_edges, day_index, side="right")
        return (ie * self.n_pop + ip) * self.n_time + it

    def config(self) -> dict:
        """The arguments that rebuild this grid, by name.

        Examples
        --------
        >>> Grid(n_error=4).config()["n_error"]
        4
        """
        return dict(n_error=self.n_error, error_range=self.error_range, kind=self.kind, power=self.power,
                    n_time=self.n_time, n_days=self.n_days, pop_edges=self.pop_edges)
