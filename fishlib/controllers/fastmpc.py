"""A structure-exploiting projected Newton solver for MPC1's NLP, one problem or many at once.

MPC1's NLP (:class:`fishlib.controllers.MPC1`) is tiny: ``N`` feeding rates in a box, one state,
single shooting through the plant's own day step. This module solves it without a general NLP
solver, in C code that CasADi generates from :func:`fishlib.model.step_biomass` and a small
hand-written driver (:data:`DRIVER`) compiled once per machine:

* **Derivatives by the structure.** The cost, its gradient and its dense ``N x N`` Hessian come
  from one generated function (``fgh``). The stage map ``x_{k+1} = Phi_k(x_k, f_k)`` has one
  state and one input, so its first and second derivatives are a 2-vector and a 2x2 matrix;
  the sensitivities ``S_k = dx_k / df`` (a row each) and the adjoint of the tracking terms
  assemble the exact Hessian in ``O(N^2)``: ``H = 2 lam I + sum_k c_k'' S_k^T S_k +
  sum_k mu_{k+1} Z_k^T (d^2 Phi_k) Z_k`` with ``Z_k = [S_k; e_k]`` and ``mu`` the adjoint.
  CasADi's own ``hessian`` of the single-shooting cost needs 1.8x the operations.
* **Projected Newton** (Bertsekas 1982) for the box ``f_min <= f <= f_max``: the variables
  within ``eps = min(1e-3, r)`` of a bound with the gradient pushing outward are held at that
  bound (``r`` the projected-gradient residual below); on the others a Newton step with the
  exact reduced Hessian, shifted (``+ mu I``) until its Cholesky factor exists; an Armijo
  backtracking search (sigma 1e-4, halving) along the projected path, whose full step is
  evaluated with ``fgh`` (cost, gradient and Hessian at once: from a warm start it is nearly
  always taken, and they are the next iteration's; a shorter step is priced by ``cost``
  alone; this cut a batch's time by a fifth against pricing every step by ``cost``); the sufficient decrease
  allows the rounding of J (``4e-16 |J|``), without which a step from a point just above the
  tolerance, whose decrease (~1e-20) is below J's last bit, would be refused. Where even that
  cannot judge (the full step's predicted decrease ``|g^T (x_new - x)|`` at most
  :data:`ROUNDING_FLOOR` ``|J|``, 64 ulps: the gradient on the free variables is then ~1e-10
  and the step ~1e-10), the full Newton step is taken without a test: there the quadratic
  model is exact to rounding, while J's noise made Armijo halve the step 14-29 times and a
  problem stall at ``r ~ 1.1e-10`` until ``max_iter`` (2 of a season's 256 mornings at a
  small cost J ~ 1e-3 did, and took two thirds of the batch's time).
* **Stopping rule:** ``r = max_i |f_i - clip(f_i - g_i)| <= tol`` (default 1e-10; the
  gradient is about 1e-2 here, so this is the first-order optimality measure of a bound-
  constrained NLP, the quantity the SQP's and IPOPT's tolerances bound too). Warm-started
  from yesterday's plan shifted by a day, a solve takes 1-3 Newton steps.
* **Status** per problem: 0 converged, 1 ``max_iter`` reached, 2 line search failed,
  3 non-finite value. MPC1 re-solves any day with status != 0 with its SQP, so a Newton
  failure is recorded and survived like any other.
* **Batched:** :meth:`NewtonSolver.solve` takes B problems (columns) and solves them in
  one C call, one after the other (the same code per problem, so a problem's answer does not
  depend on the batch it is in: bit-identical to solving it alone; tests check it).

Without a C compiler (``cc``/``gcc``) the same algorithm runs in Python over the CasADi
functions (:meth:`NewtonSolver.solve_python`), about 50x slower; the tests compare the two.

Decisions taken here: the tolerance is absolute (the cost's scale is fixed by its relative
tracking errors); the Hessian shift starts at ``1e-10 max(1, max|H_ii|)`` and grows tenfold; a
line search that cannot decrease the cost in 40 halvings reports status 2 rather than
accepting a step.

Examples
--------
>>> import numpy as np
>>> from fishlib import Params
>>> s = NewtonSolver(6, 0.002, Params.for_cases())
>>> p = np.r_[620.0, 10, [29.7] * 6, [6.0] * 6, [0.02] * 6, np.linspace(63, 70, 6)]
>>> x, info = s.solve(np.full(6, 1.0), p, 0.1, 1.0)
>>> [round(float(v), 4) for v in x[:2, 0]], int(info["status"][0])
([0.6795, 0.7102], 0)
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
import threading
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from .. import model
from ..batching import LockstepSolver
from ..checks import check_int, check_real

#: A full Newton step whose predicted decrease ``|g^T (x_new - x)|`` is at most this times ``|J|``
#: is taken without the line search: 64 ulps, where J's own rounding (a few ulps of |J|) hides any
#: decrease and Armijo's test only measures noise (module docstring).
ROUNDING_FLOOR = 64 * np.finfo(float).eps

#: status codes of a solve
STATUS = {0: "Solve_Succeeded", 1: "Maximum_Iterations_Exceeded", 2: "Line_Search_Failed", 3: "Nonfinite_Value"}

#: The C driver: projected Newton over the generated ``fgh`` (cost, gradient, Hessian) and ``cost``.
DRIVER = r"""
#include <math.h>
#include <string.h>
#define NX %(N)d
#define NPAR %(NP)d
#define NQ %(NQ)d
#define ROUNDING_FLOOR %(FLOOR).17g

static int fm_chol(double *A, int n) {            /* in place, lower, row-major n x n */
  for (int j = 0; j < n; ++j) {
    double s = A[j * n + j];
    for (int k = 0; k < j; ++k) s -= A[j * n + k] * A[j * n + k];
    if (!(s > 0.0)) return 1;
    s = sqrt(s);
    A[j * n + j] = s;
    for (int i = j + 1; i < n; ++i) {
      double t = A[i * n + j];
      for (int k = 0; k < j; ++k) t -= A[i * n + k] * A[j * n + k];
      A[i * n + j] = t / s;
    }
  }
  return 0;
}

static double fm_cost(const double *x, const double *q) {
  const casadi_real *arg[COSTQ_SZ_ARG]; casadi_real *res[COSTQ_SZ_RES];
  casadi_int iw[COSTQ_SZ_IW + 1]; casadi_real w[COSTQ_SZ_W + 1]; double J;
  arg[0] = x; arg[1] = q; res[0] = &J;
  costq(arg, res, iw, w, 0);
  return J;
}

static double fm_clip(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

/* one problem: x0, p, lo, hi in; x, info = (J, r, iterations, status) out */
static void fm_one(const double *x0, const double *p, const double *lo, const double *hi, double tol,
                   int max_iter, double *x, double *info) {
  const casadi_real *arg[FGHQ_SZ_ARG]; casadi_real *res[FGHQ_SZ_RES];
  casadi_int iw[FGHQ_SZ_IW + 1]; casadi_real w[FGHQ_SZ_W + 1];
  const casadi_real *argn[FGHQ_SZ_ARG]; casadi_real *resn[FGHQ_SZ_RES];
  double q[NQ];   /* the water's factors of the horizon, once a problem (newton_functions) */
  {
    const casadi_real *a[PRE_SZ_ARG]; casadi_real *o[PRE_SZ_RES];
    casadi_int iwp[PRE_SZ_IW + 1]; casadi_real wp[PRE_SZ_W + 1];
    a[0] = p; o[0] = q;
    pre(a, o, iwp, wp, 0);
  }
  double J, g[NX], H[NX * NX], A[NX * NX], d[NX], xn[NX], rhs[NX], Jn, gn[NX], Hn[NX * NX];
  int fr[NX], it = 0, status = 1, have = 0;   /* have: J, g, H already evaluated at x (the full step's) */
  double r = INFINITY;
  for (int i = 0; i < NX; ++i) x[i] = fm_clip(x0[i], lo[i], hi[i]);
  arg[0] = x; arg[1] = q; res[0] = &J; res[1] = g; res[2] = H;
  argn[0] = xn; argn[1] = q; resn[0] = &Jn; resn[1] = gn; resn[2] = Hn;
  for (it = 0; ; ++it) {
    if (!have) fghq(arg, res, iw, w, 0);
    have = 0;
    int finite = isfinite(J);
    r = 0.0;
    for (int i = 0; i < NX; ++i) {
      finite &= isfinite(g[i]);
      double e = fabs(x[i] - fm_clip(x[i] - g[i], lo[i], hi[i]));
      if (e > r) r = e;
    }
    for (int i = 0; i < NX * NX; ++i) finite &= isfinite(H[i]);
    if (!finite) { status = 3; break; }
    if (r <= tol) { status = 0; break; }
    if (it >= max_iter) { status = 1; break; }
    double eps = r < 1e-3 ? r : 1e-3;
    int nf = 0;
    for (int i = 0; i < NX; ++i) {
      int act = (x[i] <= lo[i] + eps && g[i] > 0.0) || (x[i] >= hi[i] - eps && g[i] < 0.0);
      fr[i] = !act;
      if (fr[i]) nf++;
    }
    int idx[NX], m = 0;
    for (int i = 0; i < NX; ++i) if (fr[i]) idx[m++] = i;
    double scale = 1.0;
    for (int a = 0; a < nf; ++a) { double h = fabs(H[idx[a] * NX + idx[a]]); if (h > scale) scale = h; }
    double mu = 0.0;
    for (int tries = 0; ; ++tries) {
      for (int a = 0; a < nf; ++a)
        for (int b = 0; b < nf; ++b) A[a * nf + b] = H[idx[a] * NX + idx[b]] + (a == b ? mu : 0.0);
      if (nf == 0 || !fm_chol(A, nf)) break;
      mu = mu > 0.0 ? 10.0 * mu : 1e-10 * scale;
      if (tries > 60) { nf = -1; break; }
    }
    if (nf < 0) { status = 3; break; }
    /* solve L L^T d = -g_free */
    for (int a = 0; a < nf; ++a) {
      double t = -g[idx[a]];
      for (int k = 0; k < a; ++k) t -= A[a * nf + k] * rhs[k];
      rhs[a] = t / A[a * nf + a];
    }
    for (int a = nf - 1; a >= 0; --a) {
      double t = rhs[a];
      for (int k = a + 1; k < nf; ++k) t -= A[k * nf + a] * rhs[k];
      rhs[a] = t / A[a * nf + a];
    }
    for (int i = 0; i < NX; ++i) d[i] = 0.0;
    for (int a = 0; a < nf; ++a) d[idx[a]] = rhs[a];
    double alpha = 1.0;
    int ok = 0;
    for (int ls = 0; ls < 40; ++ls, alpha *= 0.5) {
      double dec = 0.0;
      for (int i = 0; i < NX; ++i) {
        xn[i] = fr[i] ? fm_clip(x[i] + alpha * d[i], lo[i], hi[i]) : (g[i] > 0.0 ? lo[i] : hi[i]);
        dec += g[i] * (xn[i] - x[i]);
      }
      if (ls == 0) {   /* the full step, nearly always taken: its J, g and H at once (module docstring) */
        fghq(argn, resn, iw, w, 0);
        /* its predicted decrease below J's rounding: J cannot judge it (module docstring) */
        if (fabs(dec) <= ROUNDING_FLOOR * fabs(J)) { ok = have = 1; break; }
      } else {
        Jn = fm_cost(xn, q);
      }
      if (isfinite(Jn) && Jn <= J + 1e-4 * dec + 4e-16 * fabs(J)) { ok = 1; have = ls == 0; break; }   /* + rounding of J */
    }
    if (!ok) { status = 2; break; }
    memcpy(x, xn, sizeof(xn));
    if (have) { J = Jn; memcpy(g, gn, sizeof(gn)); memcpy(H, Hn, sizeof(Hn)); }
  }
  info[0] = J; info[1] = r; info[2] = (double)it; info[3] = (double)status;
}

/* B problems, each stored contiguously (column k of the caller's (N, B) arrays, Fortran order) */
void fm_solve(int B, const double *x0, const double *p, const double *lo, const double *hi, double tol,
              int max_iter, double *x, double *info) {
  for (int k = 0; k < B; ++k)
    fm_one(x0 + k * NX, p + k * NPAR, lo + k * NX, hi + k * NX, tol, max_iter, x + k * NX, info + 4 * k);
}
"""


def _ops():
    """CasADi backend whose powers ``w**m, w**n`` are ``exp(m log w), exp(n log w)``.

    One log and two exps a stage instead of two pows, and their derivatives reuse them
    (``d/dw exp(m log w) = m exp(m log w) / w``) where those of ``pow`` are pows again: the
    generated Hessian has 3x fewer transcendental calls. The values agree with ``**`` to
    rounding (a few 1e-16 relative).
    """
    import casadi as ca

    def powers(w, m, n):
        lw = ca.log(w)
        return ca.exp(m * lw), ca.exp(n * lw)

    return SimpleNamespace(exp=ca.exp, fmin=ca.fmin, fmax=ca.fmax, where=ca.if_else, floor=ca.floor, powers=powers)


def newton_functions(horizon: int, lam: float, params):
    """CasADi functions ``fgh(f, p) -> (J, grad, Hessian)`` and ``cost(f, p) -> J`` of MPC1's NLP.

    ``p`` is MPC1's parameter vector ``[xi0, n, T(N), DO(N), UIA(N), ref(N)]``; the cost is
    MPC1's (see its docstring). The Hessian is assembled from the stage derivatives (module
    docstring); the tests compare it with CasADi's ``hessian`` of MPC1's own NLP.

    Examples
    --------
    >>> from fishlib import Params
    >>> fgh, cost = newton_functions(6, 0.002, Params.for_cases())
    >>> fgh.size_out(2), cost.size_out(0)
    ((6, 6), (1, 1))
    """
    from ..params import Params
    if not isinstance(params, Params):
        raise ValueError(f"params must be a fishlib Params, got {type(params).__name__}")

    return _composed(newton_parts(horizon, lam, params))


def _composed(parts):
    """``fgh(f, p)`` and ``cost(f, p)`` from :func:`newton_parts` (``q = pre(p)`` inlined)."""
    import casadi as ca

    pre, fghq, costq = parts
    N = fghq.size1_in(0)
    F, P = ca.SX.sym("f", N), ca.SX.sym("p", 2 + 4 * N)
    Q = pre(P)
    fgh = ca.Function("fgh", [F, P], list(fghq(F, Q)), {"cse": True})
    cost = ca.Function("cost", [F, P], [costq(F, Q)], {"cse": True})
    return fgh, cost


def newton_parts(horizon: int, lam: float, params):
    """``pre(p) -> q``, ``fghq(f, q)`` and ``costq(f, q)``: :func:`newton_functions` in two parts.

    The water of a morning's horizon is fixed while the Newton iterations move the feeding,
    so its factors (``model.water_factors``: tau, sigma, v, k, k1 of each day) are computed
    once a problem by ``pre``, not at every evaluation: ``q = [xi0, n, tau(N), sigma(N),
    v(N), k(N), k1(N), ref(N)]``. They are 3 of a stage's 27 exponentials and logarithms,
    which are most of an evaluation's time. The day step from the factors is the model's own
    (``model._coefficients``, ``model._step_numeric``: what ``step_biomass`` does with them).

    Parameters
    ----------
    horizon : int
        Days planned, in [1, 60].
    lam : float
        The feed penalty lambda of MPC1's cost (>= 0).
    params : Params
        The model the plan predicts with.

    Examples
    --------
    >>> from fishlib import Params
    >>> pre, fghq, costq = newton_parts(6, 0.002, Params.for_cases())
    >>> pre.size_out(0), fghq.size_in(1)
    ((38, 1), (38, 1))
    """
    from ..params import Params
    if not isinstance(params, Params):
        raise ValueError(f"params must be a fishlib Params, got {type(params).__name__}")
    import casadi as ca

    N = check_int("horizon", horizon, 1, 60)
    lam = check_real("lam", lam, 0.0)
    ops = _ops()
    x, f, n = (ca.SX.sym(k) for k in ("x", "f", "n"))
    wf = model.WaterFactors(*(ca.SX.sym(k) for k in model.WaterFactors._fields))
    phi = model._step_numeric(x, n, model._coefficients(f, wf, params), params, model.SUBSTEPS, ops)
    z = ca.vertcat(x, f)
    stage = ca.Function("stage", [x, f, n, *wf], [phi, ca.jacobian(phi, z), ca.hessian(phi, z)[0]],
                        {"cse": True})
    P = ca.SX.sym("p", 2 + 4 * N)
    Tv, DOv, UIAv, refp = (P[2 + k * N: 2 + (k + 1) * N] for k in range(4))
    water = [model._water_factors(Tv[k], DOv[k], UIAv[k], params, ops) for k in range(N)]
    pre = ca.Function("pre", [P], [ca.vertcat(P[0], P[1], *(ca.vertcat(*(w[j] for w in water))
                                                              for j in range(len(model.WaterFactors._fields))),
                                              refp)], {"cse": True})
    nw = len(model.WaterFactors._fields)
    F, Q = ca.SX.sym("f", N), ca.SX.sym("q", 2 + (nw + 1) * N)
    xi, nn = Q[0], Q[1]
    fac = [Q[2 + j * N: 2 + (j + 1) * N] for j in range(nw)]
    ref = Q[2 + nw * N: 2 + (nw + 1) * N]
    S = ca.SX.zeros(1, N)                  # d x_k / d F
    J, g, H = lam * ca.sumsqr(F), 2 * lam * F, 2 * lam * ca.SX.eye(N)
    kept = []
    for k in range(N):
        ph, jz, hz = stage(xi, F[k], nn, *(c[k] for c in fac))
        ek = ca.SX.zeros(1, N)
        ek[k] = 1
        Z = ca.vertcat(S, ek)
        S = jz[0] * S + jz[1] * ek
        xi = ph
        scale = nn * ref[k]
        r = (xi / nn - ref[k]) / ref[k]
        J += r**2
        dc, d2c = 2 * r / scale, 2 / scale**2   # d/dx and d2/dx2 of this morning's tracking term
        g += dc * S.T
        H += d2c * (S.T @ S)
        kept.append((Z, jz, hz, dc))
    mu = 0                                   # adjoint: d(later tracking terms) / d x_{k+1}
    for k in reversed(range(N)):
        Z, jz, hz, dc = kept[k]
        mu = dc + mu
        H += mu * (Z.T @ hz @ Z)
        mu = mu * jz[0]
    fghq = ca.Function("fghq", [F, Q], [J, ca.densify(g), ca.densify(H)], {"cse": True})
    costq = ca.Function("costq", [F, Q], [J], {"cse": True})
    return pre, fghq, costq


def _compiler():
    return shutil.which("cc") or shutil.which("gcc")


def _build_library(parts, N, NP, key) -> Path:
    """Generate, compile (``-O2``) and cache the driver with :func:`newton_parts`; return the .so."""
    import casadi as ca

    cc = _compiler()
    gen = ca.CodeGenerator("gen.c", {"with_header": False})
    for fn in parts:
        gen.add(fn)
    sizes = "".join(f"#define {fn.name().upper()}_SZ_{k.upper()} {getattr(fn, 'sz_' + k)()}\n"
                    for fn in parts for k in ("arg", "res", "iw", "w"))
    NQ = parts[0].size1_out(0)
    source = gen.dump() + "\n" + sizes + DRIVER % {"N": N, "NP": NP, "NQ": NQ, "FLOOR": ROUNDING_FLOOR}
    tag = hashlib.sha256(f"{ca.__version__}|{key!r}|{source}".encode()).hexdigest()[:20]
    cache = Path(os.environ.get("FISHLIB_CACHE", Path.home() / ".cache" / "fishlib"))
    cache.mkdir(parents=True, exist_ok=True)
    lib = cache / f"newton_{tag}.so"
    if lib.is_file():
        return lib
    with tempfile.TemporaryDirectory(dir=cache) as tmp:
        src, out = Path(tmp) / "newton.c", Path(tmp) / "lib.so"
        src.write_text(source)
        subprocess.run([cc, "-fPIC", "-shared", "-O2", str(src), "-o", str(out), "-lm"], check=True,
                       capture_output=True)
        os.replace(out, lib)   # atomic: concurrent builders never see a half-written library
    return lib


#: Solvers built in this process, by (horizon, lam, params): building costs a compilation once
#: per machine (seconds) and generating the functions ~0.1 s per process.
_CACHE: dict = {}
_LOCK = threading.Lock()


class NewtonSolver:
    """The projected Newton solver of MPC1's NLP for one configuration and model (module docstring).

    Parameters
    ----------
    horizon : int
        N, days in the horizon, in [1, 60].
    lam : float
        Feeding weight (>= 0).
    params : fishlib.Params
        The prediction model.
    tol : float
        Projected-gradient tolerance, > 0 (default 1e-10).
    max_iter : int
        Newton iterations at most, >= 1 (default 50).
    compiled : bool or None
        True: the C driver (a C compiler needed); False: the Python loop; None (default): C if a
        compiler is found.

    Examples
    --------
    >>> from fishlib import Params
    >>> solver = NewtonSolver(6, 0.002, Params.for_cases(), compiled=False)
    >>> solver.N, solver.max_iter
    (6, 50)
    >>> NewtonSolver(0, 0.002, Params.for_cases())
    Traceback (most recent call last):
    ...
    ValueError: horizon must be an integer in [1, 60], got 0
    """

    def __init__(self, horizon: int, lam: float, params, tol: float = 1e-10, max_iter: int = 50,
                 compiled: bool | None = None):
        from ..checks import check_instance
        from ..params import Params

        self.N = check_int("horizon", horizon, 1, 60)
        self.lam = check_real("lam", lam, 0.0)
        check_instance("params", params, Params, "a fishlib Params")
        if compiled is not None and not isinstance(compiled, (bool, np.bool_)):
            raise ValueError(f"compiled must be None, True or False, got {compiled!r}")
        self.tol = check_real("tol", tol, 0.0, lo_open=True)
        self.max_iter = check_int("max_iter", max_iter, 1)
        self.NP = 2 + 4 * self.N
        key = (self.N, self.lam, params)
        with _LOCK:
            if key not in _CACHE:
                parts = newton_parts(self.N, self.lam, params)
                _CACHE[key] = {"fns": _composed(parts), "parts": parts}
            entry = _CACHE[key]
            self.fgh, self.cost = entry["fns"]
            if compiled is None:
                compiled = _compiler() is not None
            if compiled and "lib" not in entry:
                if _compiler() is None:
                    raise ValueError("NewtonSolver(compiled=True) needs a C compiler (cc or gcc) on the PATH")
                lib = ctypes.CDLL(str(_build_library(entry["parts"], self.N, self.NP, key)))
                fn = lib.fm_solve
                fn.restype = None
                fn.argtypes = [ctypes.c_int] + [ctypes.c_void_p] * 4 + [ctypes.c_double, ctypes.c_int] + \
                    [ctypes.c_void_p] * 2
                entry["lib"] = (lib, fn)
        self.compiled = bool(compiled)
        self._fn = entry["lib"][1] if self.compiled else None
        self._buffers = None   # solve_one's, made on first use (a copy of a solver gets its own)

    def solve_one(self, x0, p, lo, hi):
        """One problem, the lean path of a closed loop: ``(x (N,), cost, iterations, status)``.

        ``x0``, ``lo``, ``hi`` of length N and ``p`` of length NP (float arrays); the C driver
        is called on preallocated buffers (the same code as :meth:`solve`).
        """
        if not self.compiled:
            X, info = self.solve_python(np.reshape(x0, (-1, 1)), np.reshape(p, (-1, 1)), np.reshape(lo, (-1, 1)),
                                        np.reshape(hi, (-1, 1)))
            return X[:, 0], float(info["cost"][0]), int(info["iterations"][0]), int(info["status"][0])
        b = self._buffers
        if b is None:
            arrs = [np.empty(n) for n in (self.N, self.NP, self.N, self.N, self.N, 4)]
            b = self._buffers = (arrs, [a.ctypes.data for a in arrs])
        (bx0, bp, blo, bhi, bx, binfo), ptr = b
        bx0[:], bp[:], blo[:], bhi[:] = x0, p, lo, hi
        self._fn(1, ptr[0], ptr[1], ptr[2], ptr[3], self.tol, self.max_iter, ptr[4], ptr[5])
        return bx.copy(), float(binfo[0]), int(binfo[2]), int(binfo[3])

    def solve(self, x0, p, lo, hi):
        """Solve B problems: x0 (N, B) or (N,), p (NP, B) or (NP,), bounds scalars or like x0.

        Returns ``(x, info)``: x (N, B) and a dict of arrays of length B: ``cost``,
        ``residual`` (projected gradient), ``iterations``, ``status`` (see :data:`STATUS`).
        """
        x0 = np.asarray(x0, float)
        B = 1 if x0.ndim == 1 else x0.shape[1]
        X0 = np.asfortranarray(x0.reshape(self.N, B))
        Pm = np.asfortranarray(np.asarray(p, float).reshape(self.NP, B))
        lo = np.asfortranarray(np.broadcast_to(np.asarray(lo, float).reshape(-1, 1) if np.ndim(lo) == 1
                                               else np.asarray(lo, float), (self.N, B)))
        hi = np.asfortranarray(np.broadcast_to(np.asarray(hi, float).reshape(-1, 1) if np.ndim(hi) == 1
                                               else np.asarray(hi, float), (self.N, B)))
        if not self.compiled:
            return self.solve_python(X0, Pm, lo, hi)
        X, info = np.empty((self.N, B), order="F"), np.empty((4, B), order="F")
        self._fn(B, X0.ctypes.data, Pm.ctypes.data, lo.ctypes.data, hi.ctypes.data, self.tol, self.max_iter,
                 X.ctypes.data, info.ctypes.data)
        return X, _info(info)

    def solve_python(self, X0, P, lo, hi):
        """The same algorithm as the C driver, in Python over the CasADi functions (the fallback)."""
        N = self.N
        B = X0.shape[1]
        X, info = np.empty((N, B)), np.empty((4, B))
        for b in range(B):
            L, U = lo[:, b], hi[:, b]
            x = np.clip(X0[:, b], L, U)
            p = P[:, b]
            it, status, r, have = 0, 1, np.inf, None
            while True:
                J, g, H = have if have is not None else (np.asarray(v, float) for v in self.fgh(x, p))
                J, g, have = np.asarray(J).item(), np.ravel(g), None
                r = float(np.max(np.abs(x - np.clip(x - g, L, U))))
                if not (np.isfinite(J) and np.isfinite(g).all() and np.isfinite(H).all()):
                    status = 3
                    break
                if r <= self.tol:
                    status = 0
                    break
                if it >= self.max_iter:
                    status = 1
                    break
                eps = min(r, 1e-3)
                free = ~(((x <= L + eps) & (g > 0)) | ((x >= U - eps) & (g < 0)))
                Hf = H[np.ix_(free, free)]
                d = np.zeros(N)
                if free.any():
                    scale, mu = max(1.0, float(np.max(np.abs(np.diag(Hf))))), 0.0
                    for _ in range(62):
                        try:
                            Lc = np.linalg.cholesky(Hf + mu * np.eye(Hf.shape[0]))
                            break
                        except np.linalg.LinAlgError:
                            mu = 10 * mu if mu > 0 else 1e-10 * scale
                    else:
                        status = 3
                        break
                    d[free] = np.linalg.solve(Lc.T, np.linalg.solve(Lc, -g[free]))
                alpha, ok = 1.0, False
                for ls in range(40):
                    xn = np.where(free, np.clip(x + alpha * d, L, U), np.where(g > 0, L, U))
                    if ls == 0:   # the full step: its J, g and H at once
                        full = tuple(np.asarray(v, float) for v in self.fgh(xn, p))
                        Jn = full[0].item()
                        if abs(float(g @ (xn - x))) <= ROUNDING_FLOOR * abs(J):
                            ok, have = True, full   # its predicted decrease is below J's rounding
                            break
                    else:
                        Jn = float(self.cost(xn, p))
                    if np.isfinite(Jn) and Jn <= J + 1e-4 * float(g @ (xn - x)) + 4e-16 * abs(J):
                        ok, have = True, (full if ls == 0 else None)
                        break
                    alpha *= 0.5
                if not ok:
                    status = 2
                    break
                x, it = xn, it + 1
            X[:, b], info[:, b] = x, (J, r, it, status)
        return X, _info(info)


def _info(info):
    return {"cost": info[0].copy(), "residual": info[1].copy(), "iterations": info[2].astype(int),
            "status": info[3].astype(int)}



class NewtonLockstep(LockstepSolver):
    """:class:`fishlib.batching.LockstepSolver` whose batch is one :meth:`NewtonSolver.solve` call.

    A problem passes when its Newton status is 0 (converged to the tolerance); the others are
    solved again alone by MPC1's ordinary path, as in the mapped-SQP lockstep. The returned
    bound multipliers are zeros (MPC1's Newton path does not keep them).

    Examples
    --------
    >>> from fishlib import Params
    >>> b = NewtonLockstep(NewtonSolver(6, 0.002, Params.for_cases()), 2)
    >>> b.leave()
    >>> b.active
    1
    """

    def __init__(self, newton, n_participants: int):
        if not isinstance(newton, NewtonSolver):
            raise TypeError(f"newton must be a NewtonSolver, got {type(newton).__name__}")
        self.newton = newton
        self.tol_du = self.tol_pr = newton.tol
        self.active = check_int("n_participants", n_participants, 1)
        self._cv = threading.Condition(threading.RLock())
        self._pending, self._results, self._maps = {}, {}, {}
        self.calls = 0

    def _batch(self, x0, p, lbx, ubx, lam):
        xs, info = self.newton.solve(x0, p, lbx, ubx)
        return xs, np.zeros_like(xs), info["status"] == 0
