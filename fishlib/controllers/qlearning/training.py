"""The lock-step training engine: the batched TD update and the seasons of many agents on one plant.

:func:`fishlib.controllers.qlearning.train_together` (and :meth:`QLearning.train`) run
:func:`_train_lockstep`; the day of each season is :func:`fishlib.rl.season_day`.
"""
from __future__ import annotations

import time

import numpy as np

from ...checks import (
    check_int,
    check_real,
)
from .grid import Grid


def stack_params(plants, n: int):
    """``n`` Params as one namespace of arrays (one entry per season), for the numpy model.

    The model's numpy functions broadcast over parameter arrays as over states, so a batch of
    seasons can integrate a batch of plants. The readings (growth, mortality_term, deaths_rule)
    must agree.

    Parameters
    ----------
    plants : sequence of Params
        One plant per season, sharing their readings.
    n : int
        How many (>= 1).

    Examples
    --------
    >>> from fishlib import Params
    >>> batch = stack_params([Params(), Params(h=0.4)], 2)
    >>> batch.h.tolist(), batch.growth
    ([0.8, 0.4], 'printed')
    """
    from ...params import Params

    n = check_int("n", n, 1)
    if isinstance(plants, (str, bytes, dict)) or not hasattr(plants, "__iter__"):
        raise ValueError(f"plants must be a sequence of {n} fishlib Params (plant_sampler must return {n}), "
                         f"got {plants!r:.80}")
    plants = list(plants)
    if len(plants) != n or not all(isinstance(p, Params) for p in plants):
        raise ValueError(f"plants must be {n} fishlib Params (plant_sampler must return {n}), "
                         f"got {len(plants)} items")
    out = {}
    for name in plants[0].__dataclass_fields__:
        vals = [getattr(p, name) for p in plants]
        if isinstance(vals[0], str):  # the readings (growth, mortality_term, deaths_rule)
            if len(set(vals)) != 1:
                raise ValueError(f"plant_sampler's plants must share one {name} reading, got {sorted(set(vals))}")
            out[name] = vals[0]
        else:
            out[name] = np.asarray(vals, float)
    from types import SimpleNamespace

    return SimpleNamespace(**out)


def row_max(X: np.ndarray) -> np.ndarray:
    """``X.max(axis=1)``, column by column: numpy reduces a short last axis slowly.

    A kernel: the values of ``X`` are unchecked (only its shape and dtype), and a NaN
    propagates to its row's maximum as in ``X.max(axis=1)``.

    Parameters
    ----------
    X : ndarray
        A 2-D numeric array with at least one column.

    Examples
    --------
    >>> row_max(np.array([[1.0, 3.0], [2.0, -1.0]])).tolist()
    [3.0, 2.0]
    """
    if not (isinstance(X, np.ndarray) and X.ndim == 2 and X.shape[1] >= 1 and X.dtype.kind in "iuf"):
        raise ValueError(f"X must be a 2-D numeric array with at least one column, got {X!r}")
    return _row_max(X)


def _row_max(X):   # the trainer's inner loop: unchecked
    out = X[:, 0].copy()
    for c in range(1, X.shape[1]):
        np.maximum(out, X[:, c], out=out)
    return out


def td_update(Q: np.ndarray, s, a, r, s_next, done, alpha, gamma) -> None:
    """In place: Q[s,a] += alpha * (mean TD error of the batch entries at (s,a)).

    ``Q`` has shape (n_states, n_actions); ``s, a, r, s_next, done`` are equal-length arrays
    (one entry per season). TD error = r + gamma max_a' Q[s', a'] (0 if done) - Q[s, a], all
    read from ``Q`` before the update: one update towards the batch's mean target, so the
    result does not depend on the order of the seasons. With one entry per (s, a) it is
    Watkins' update exactly. ``alpha`` is a number or one per cell of ``Q`` (its shape),
    ``gamma`` a number or one per entry: :func:`train_together` stacks several agents' tables.

    Parameters
    ----------
    Q : ndarray
        The table, (n_states, n_actions), updated in place.
    s, a, s_next : ndarray of int
        State, action and next state of each season.
    r : ndarray
        The rewards (finite).
    done : ndarray of bool
        Whether each transition ends its season.
    alpha : float or ndarray
        Learning rate, in [0, 1] (or one per cell of ``Q``).
    gamma : float or ndarray
        Discount, in [0, 1) (or one per season).

    Examples
    --------
    >>> Q = np.zeros((2, 2))
    >>> td_update(Q, np.array([0]), np.array([1]), np.array([-1.0]), np.array([1]), np.array([True]), 0.5, 0.9)
    >>> Q.tolist()
    [[0.0, -0.5], [0.0, 0.0]]

    Checked at entry (the trainer calls an unchecked twin): ``Q`` a 2-D float array whose
    values are finite or ``-inf`` (an action a stacked agent does not have), the indices
    integer arrays inside ``Q``, ``r`` finite, ``done`` booleans, ``alpha`` in [0, 1],
    ``gamma`` in [0, 1); anything else raises ValueError naming the argument, before ``Q``
    changes.
    """
    _check_td(Q, s, a, r, s_next, done, alpha, gamma)
    _td_update(Q, s, a, r, s_next, done, alpha, gamma)


def _check_td(Q, s, a, r, s_next, done, alpha, gamma) -> None:
    if not (isinstance(Q, np.ndarray) and Q.ndim == 2 and Q.shape[0] >= 1 and Q.shape[1] >= 1
            and Q.dtype.kind == "f" and Q.flags.writeable):
        raise ValueError(f"Q must be a writable 2-D float array (n_states, n_actions), got {Q!r:.80}")
    if np.isnan(Q).any() or np.isposinf(Q).any():
        raise ValueError("Q must hold finite values (or -inf for an action a state does not have), found NaN or +inf")
    n = None
    for name, idx, size in (("s", s, Q.shape[0]), ("a", a, Q.shape[1]), ("s_next", s_next, Q.shape[0])):
        ok = isinstance(idx, np.ndarray) and idx.ndim == 1 and idx.dtype.kind in "iu"
        if not ok or (idx.size and (idx.min() < 0 or idx.max() >= size)):
            raise ValueError(f"{name} must be a 1-D integer array of indices in [0, {size - 1}], got {idx!r:.80}")
        n = idx.size if n is None else n
        if idx.size != n:
            raise ValueError(f"{name} must have one entry per season like s ({n}), got {idx.size}")
    if not (isinstance(r, np.ndarray) and r.shape == (n,) and r.dtype.kind in "iuf" and np.isfinite(r).all()):
        raise ValueError(f"r must be a 1-D array of {n} finite rewards (one per season), got {r!r:.80}")
    if not (isinstance(done, np.ndarray) and done.shape == (n,) and done.dtype.kind == "b"):
        raise ValueError(f"done must be a 1-D boolean array of {n} entries (one per season), got {done!r:.80}")
    for name, value, shape, hi_open in (("alpha", alpha, Q.shape, False), ("gamma", gamma, (n,), True)):
        if np.ndim(value) == 0:
            check_real(name, value, 0.0, 1.0, hi_open=hi_open)
            continue
        arr = np.asarray(value)
        inside = arr.dtype.kind in "iuf" and np.isfinite(arr).all() and (arr >= 0).all()
        inside = inside and ((arr < 1).all() if hi_open else (arr <= 1).all())
        if arr.shape != shape or not inside:
            raise ValueError(f"{name} must be a number in [0, 1{')' if hi_open else ']'} or an array of them of shape "
                             f"{shape}, got {value!r:.80}")


def _td_update(Q, s, a, r, s_next, done, alpha, gamma) -> None:   # the trainer's: unchecked
    n_a = Q.shape[1]
    future = np.where(done, 0.0, _row_max(Q[s_next]))
    td = r + gamma * future - Q[s, a]
    flat = s * n_a + a
    if Q.size <= 8 * flat.size:
        sums = np.bincount(flat, weights=td, minlength=Q.size)
        counts = np.bincount(flat, minlength=Q.size)
        hit = np.flatnonzero(counts)
        sums, counts = sums[hit], counts[hit]
    else:  # a large (stacked) table: bin the visited cells only, the same sums in the same order
        hit, inverse = np.unique(flat, return_inverse=True)
        sums, counts = np.bincount(inverse, weights=td), np.bincount(inverse)
    step = alpha if np.ndim(alpha) == 0 else np.asarray(alpha).reshape(-1)[hit]
    Q.reshape(-1)[hit] += step * (sums / counts)


def _train_lockstep(jobs, bar) -> None:
    """The training loop of :func:`train_together`, for jobs of one plant and one season length.

    A job's ``scenario`` is a list (see :func:`train_together`): its "variants" are laid out
    one after the other, and season ``j`` of each round of job ``k`` runs on the job's
    variant ``j mod len``; with one scenario per job the variant of a season is its job.
    """
    import pandas as pd

    from ...model import WaterFactors, water_factors
    from ...rl import season_day

    K, n_days = len(jobs), jobs[0].scenario[0].n_days
    agents = [j.agent for j in jobs]
    scenarios = [sc for j in jobs for sc in j.scenario]              # every job's variants, in order
    n_var = np.array([len(j.scenario) for j in jobs])
    var_off = np.concatenate([[0], np.cumsum(n_var)[:-1]])
    grids = [Grid(**a.grid_config, n_days=n_days) for a in agents]
    n_a = np.array([a.levels.size for a in agents])
    n_s = np.array([g.n_states for g in grids])
    s_off = np.concatenate([[0], np.cumsum(n_s)[:-1]])
    lv_off = np.concatenate([[0], np.cumsum(n_a)[:-1]])
    levels = np.concatenate([a.levels for a in agents])
    # the agents' tables stacked, each in its own rows; -inf pads an agent with fewer actions
    # (never the greatest, so argmax and max see only its own actions)
    Q = np.where(np.arange(n_a.max()) < np.repeat(n_a, n_s)[:, None], 0.0, -np.inf)
    cell_job = np.repeat(np.arange(K), n_s * Q.shape[1])
    rngs = [np.random.default_rng(j.seed) for j in jobs]
    sampler, p = jobs[0].plant_sampler, jobs[0].params
    plant_rng = np.random.default_rng([jobs[0].seed, 1])
    if sampler is None:
        # each scenario's water factors by day, from Python floats as a lone season computes them
        W = np.array([[water_factors(*x, p) for x in zip(s.T.tolist(), s.DO.tolist(), s.UIA.tolist())]
                      for s in scenarios]).transpose(1, 2, 0)   # (day, factor, variant)
    else:   # a sampler's job trains alone: its factors follow the plants drawn each round
        T, DO, UIA = (scenarios[0].T.tolist(), scenarios[0].DO.tolist(), scenarios[0].UIA.tolist())
    # the reference of each morning, the last day's again for the morning after the season
    ref = np.array([np.append(s.reference, s.reference[-1]) for s in scenarios]).T
    grid_key = [(g.kind, g.n_error, g.error_range, g.power, g.n_time) for g in grids]
    episodes = np.array([j.episodes for j in jobs])
    done_eps, steps = np.zeros(K, dtype=np.int64), np.zeros(K, dtype=np.int64)
    rows = [[] for _ in range(K)]
    t0 = time.perf_counter()
    while (done_eps < episodes).any():
        on = np.flatnonzero(done_eps < episodes)
        B = np.array([min(agents[k].n_envs, episodes[k] - done_eps[k]) for k in on])
        start = np.concatenate([[0], np.cumsum(B)[:-1]])
        sl = [slice(a, a + b) for a, b in zip(start, B)]
        job, N = np.repeat(on, B), int(B.sum())   # the job of each season of the round
        # the variant (scenario) of each season: the job's j-th season runs on its (j mod len)-th
        src = np.concatenate([var_off[k] + np.arange(b) % n_var[k] for k, b in zip(on, B)])

        def per_season(values):
            return np.repeat(np.asarray(values)[on], B)

        def per_variant(values):
            return np.asarray(values)[src]

        eps = [agents[k]._epsilon(done_eps[k], episodes[k]) for k in on]
        # the learning rate decays linearly to alpha_end so that the greedy policy settles
        alpha = [agents[k].alpha + (agents[k].alpha_end - agents[k].alpha) * done_eps[k] / episodes[k] for k in on]
        eps_env = np.repeat(eps, B)
        eps_env[start] = 0.0   # season 0 of each round is greedy: the learning curve
        alpha_job = np.zeros(K)
        alpha_job[on] = alpha
        alpha_cell = alpha_job[cell_job]
        gamma = per_season([a.gamma for a in agents])
        lam = per_season([a.lam for a in agents])
        shaping = per_season([a.shaping for a in agents])
        phi = per_season([a._phi_scale for a in agents])
        n_fish = per_variant([float(s.n_fish) for s in scenarios])
        base, lv_base = per_season(s_off), per_season(lv_off)
        by_grid: dict = {}
        for k in on:
            by_grid.setdefault(grid_key[k], []).append(k)
        same_grid = [(grids[m[0]], np.isin(job, m)) for m in by_grid.values()]

        def index(e, alive_frac, i):
            # each job's own Grid.index, offset to its rows of the stacked table
            if len(same_grid) == 1:
                return base + same_grid[0][0]._index(e, alive_frac, i)
            cells = np.empty(N, dtype=np.int64)
            for g, sel in same_grid:
                cells[sel] = g._index(e[sel], alive_frac[sel], i)
            return base + cells

        if sampler is not None:   # one plant per season of the round (vectorised Params)
            p = stack_params(sampler(plant_rng, N), N)
        greedy_before = Q.argmax(axis=1)
        biomass = per_variant([s.w0 * s.n_fish for s in scenarios])
        alive = per_variant([int(s.n_fish) for s in scenarios]).astype(np.int64)
        weight, carry = per_variant([s.w0 for s in scenarios]).astype(float), np.zeros(N)
        ret, sq, ran = np.zeros(N), np.zeros(N), np.zeros(N, dtype=np.int64)
        e = (weight - ref[0][src]) / ref[0][src]
        s = index(e, alive / n_fish, 0)
        running = np.ones(N, dtype=bool)
        live, stepping = list(range(on.size)), None   # the jobs still stepping (None: all)
        u, pick = np.empty(N), np.empty(N, dtype=np.int64)
        for i in range(n_days):
            for m in live:
                k = on[m]
                rngs[k].random(out=u[sl[m]])
                pick[sl[m]] = rngs[k].integers(0, int(n_a[k]), size=int(B[m]))
            sq += e * e if stepping is None else np.where(stepping, e * e, 0.0)
            a = np.where(u < eps_env, pick, Q[s].argmax(axis=1))
            f = levels[lv_base + a]
            water = WaterFactors(*W[i][:, src]) if sampler is None else water_factors(T[i], DO[i], UIA[i], p)
            ref_next = ref[i + 1][src]
            biomass, alive, _, carry, weight, r = season_day(biomass, alive, f, water, p, carry, ref_next, lam)
            last = i + 1 >= n_days
            done = (alive == 0) | last
            ret += r
            ran += running
            if not last:
                e_next = (weight - ref_next) / ref_next
                s_next = index(e_next, alive / n_fish, i + 1)
            else:
                e_next = np.zeros(N)  # potential of the terminal state is 0
                s_next = s
            r_learn = r
            if shaping.any():
                # potential-based shaping, Phi(e) = -e**2 / (1 - gamma) on the exact error;
                # Phi = 0 at a terminal state, as policy invariance needs
                e_end = np.where(done, 0.0, e_next)
                r_learn = np.where(shaping, r + (e * e - gamma * e_end * e_end) * phi, r)
            # seasons whose fish died out earlier take no further part in learning
            if running.all():
                _td_update(Q, s, a, r_learn, s_next, done, alpha_cell, gamma)
            else:
                idx = np.flatnonzero(running)
                _td_update(Q, s[idx], a[idx], r_learn[idx], s_next[idx], done[idx], alpha_cell, gamma[idx])
            running &= ~done
            s, e = s_next, e_next
            going = np.logical_or.reduceat(running, start)
            if not going[live].all():   # a job whose seasons all ended stops, as a lone training breaks
                live = [m for m in live if going[m]]
                if not live:
                    break
                stepping = np.repeat(going, B)
        greedy = Q.argmax(axis=1)
        rmse = 100.0 * np.sqrt(sq / n_days)
        for m, k in enumerate(on):
            rs, es = slice(s_off[k], s_off[k] + n_s[k]), sl[m]
            done_eps[k] += B[m]
            steps[k] += ran[es].sum()
            rows[k].append(dict(episodes=int(done_eps[k]), epsilon=eps[m], alpha=alpha[m],
                                mean_return=float(ret[es].mean()), mean_rmse_pct=float(rmse[es].mean()),
                                greedy_return=float(ret[es][0]), greedy_rmse_pct=float(rmse[es][0]),
                                policy_error=int(np.count_nonzero(greedy[rs] != greedy_before[rs]))))
            bar.update(int(B[m]))
    seconds = time.perf_counter() - t0
    for k, (a, j) in enumerate(zip(agents, jobs)):
        a.Q = Q[s_off[k]:s_off[k] + n_s[k], :n_a[k]].copy()
        a.grid, a.history, a.train_time_s = grids[k], pd.DataFrame(rows[k]), seconds
        a.env_steps, a.trained_on = int(steps[k]), " + ".join(sc.name for sc in j.scenario)
