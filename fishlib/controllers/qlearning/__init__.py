"""Model-free feeding: tabular Q-learning (paper Sec. 3.4, after Chahid et al. 2022).

The agent learns from seasons of :mod:`fishlib.rl` only (it never reads the model's
equations) and, once trained, is a controller under the common contract, so
``fishlib.simulate`` runs it like any other.

Readings we chose where the paper is silent:

* **State.** The paper discretises "fish weight and population". We discretise the
  relative tracking error e = (w - w_ref)/w_ref instead of w itself: e is the mean weight
  measured against the day's reference, it is what the reward penalises, and one grid fits
  the whole season (a weight grid would need cells from 6 g to 1.5 kg, most of them unused
  on any given day). Added to it: the fraction of fish alive (3 bins; under the default
  floor deaths rule only the Case 3 spike kills fish) and, optionally, the time of the season
  (``n_time`` equal blocks; default 1, i.e. no time feature, see below).
* **Actions.** By default two levels, f in {0.1, 1} (bang-bang's). The value of one day's
  feeding is small: under a bang-bang continuation (:func:`bangbang_action_values`; gamma
  0.9, Case 1, days 40-110) Q(f=1) - Q(f=0.9) is about a tenth of Q(f=1) - Q(f=0.1); the
  Q-learning chapter prints both. With ten
  levels the table must resolve the small gaps, and the noise of the aggregated cells
  (many mornings of different e and water share one cell) drowns them: the greedy policy
  fed 0.1-0.9 on days the fish were 10-30 % below the reference (RMSE 19-22 % against
  bang-bang's 16-17 %). With two levels every action gets half the exploration and the
  gap is ten times larger.
* **Time blocks** (``n_time`` > 1) hurt in the measurements: a season crossing a block or
  error-cell boundary compares two cells whose values are averages over different days
  of the 56-day temperature cycle, and the greedy policy chose f = 0.1 at e = -0.28 on the
  last day of a block because the other cell *looked* better. The policy the reward asks
  for here (feed fully while below the reference) does not need the time, so the default
  drops it.
* **Grid.** ``grid="uniform"`` spaces the error cells evenly over ``[-error_range,
  error_range]``; ``grid="variable"`` uses as many cells, spaced as ``error_range *
  sign(u) |u|**power`` for u uniform in [-1, 1], so cells are finest near e = 0 where a
  tracking trajectory lives (the paper's remark on Kushner's variable-resolution grids).
  Errors outside the range fall into the end cells.
* **Batch semantics.** Training runs ``n_envs`` seasons in lock-step sharing one Q-table.
  On each day all TD targets are computed from the table as it was that morning; every
  visited (s, a) then moves by ``alpha`` times the *mean* TD error of the seasons that
  visited it (:func:`td_update`, summed with ``np.bincount``). This is order-free, hence
  deterministic, and for one season it is the textbook update
  Q <- Q + alpha [r + gamma max Q' - Q].
* **Exploration.** epsilon decays linearly from ``eps_start`` to ``eps_end`` over the first
  ``explore_fraction`` of the episodes. Season 0 of every round is greedy (epsilon = 0): it
  measures the current policy (the learning curves) and still updates the table.
* **Initial table** zero: every reward is negative, so untried actions look best and are
  tried (optimism in the face of uncertainty). With shaping on, rewards can be positive and
  this no longer holds, one more reason shaping is off by default.

The package, by job: :mod:`.grid` (the discretisation), :mod:`.agent` (the controller, its
files and :func:`train_together`), :mod:`.training` (the lock-step engine and the TD update)
and :mod:`.inspection` (the chapter's readings of a trained table).
"""
from .agent import DEFAULT_FEED_LEVELS, Job, QLearning, train_together
from .grid import GRIDS, POP_EDGES, Grid
from .inspection import bangbang_action_values, generalisation, q_table_frame, season_states, td_example
from .training import row_max, stack_params, td_update

__all__ = ["DEFAULT_FEED_LEVELS", "GRIDS", "POP_EDGES", "Grid", "Job", "QLearning", "bangbang_action_values",
           "generalisation", "q_table_frame", "row_max", "season_states", "stack_params", "td_example", "td_update",
           "train_together"]
