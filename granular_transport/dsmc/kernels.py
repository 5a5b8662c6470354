r"""Compiled (numba) collision kernels of the DSMC of the homogeneous cooling state.

Importing this module imports numba; :mod:`granular_transport.dsmc.homogeneous` and
:mod:`granular_transport.dsmc.green_kubo` import it only inside the functions that use the
``"numba"`` backend, so ``import granular_transport`` never needs numba.

The algorithm is the one of the numpy ``"sequential"`` scheme (``docs/dsmc.md`` section 1), run
one candidate at a time, which is the Bird/Kac chain itself:

- a candidate pair (i, j) is drawn uniformly and accepted with probability :math:`|g|/g_{\max}`;
- :math:`\hat\sigma` is drawn on the hemisphere :math:`g\cdot\hat\sigma>0` with weight
  :math:`g\cdot\hat\sigma` (3D: :math:`(g\cdot\hat\sigma)\hat\sigma = (g-|g|n)/2` with n uniform on
  the sphere; 2D: :math:`\sin\theta` uniform on (-1, 1));
- :math:`v_i' = v_i - \frac{1+\alpha}{2}(g\cdot\hat\sigma)\hat\sigma`,
  :math:`v_j' = v_j + \frac{1+\alpha}{2}(g\cdot\hat\sigma)\hat\sigma`.

The majorant is :math:`g_{\max} = m_1 + m_2`, where :math:`m_1 \ge m_2` are running upper bounds
of the two largest speeds (every speed is :math:`\le m_1` and all but at most one are
:math:`\le m_2`, so :math:`|g| \le |v_i| + |v_j| \le g_{\max}`: no collision is ever clipped).
They are updated after every collision and recomputed exactly at every refresh (every sample of
the HCS run, every ``renorm_tau`` of the Green-Kubo run).

Rescaling to constant temperature is exact and continuous: the velocities are stored in
arbitrary units, the kinetic energy is tracked through the collisions, and every observable is
taken in units of the current :math:`v_0 = (4E/(dN))^{1/2}`. The scaled time :math:`\tau`
(unit :math:`1/\nu_0` of the current temperature) advances by
:math:`\Delta\tau = 2 v_0/(N K_\nu g_{\max})` per candidate, with
:math:`K_\nu = \sqrt2(d+2)\Gamma(d/2)/(8\Gamma((d+1)/2))` the collision frequency per particle
in units of :math:`\nu_0` per unit :math:`\langle|c_1-c_2|\rangle` (:func:`collision_frequency_prefactor`).
Rounding adds to the momentum and, unlike the thermal motion, it does not cool, so it is set back
to zero regularly: in the HCS run at every sample, where the velocities are also multiplied by a
power of two (exact) when :math:`v_0` has drifted by more than a factor :math:`\sqrt2`; in the
Green-Kubo run at every renormalisation to :math:`v_0 = 1` (with the flux totals recomputed from
scratch), done when :math:`v_0` has drifted by more than :math:`\sqrt2` and at least every
``_FULL_EVERY`` refreshes.  Both are changes of units only.

Green-Kubo flux totals: per collision the old and new velocities of the pair are logged, and the
log is folded into the totals in vectorised batches before every use (:func:`_fold`).

Random numbers: xoshiro256** (Blackman & Vigna 2018), one independent stream per replica,
seeded from :class:`numpy.random.SeedSequence`. A replica is processed by one thread from
start to end, so the results do not depend on the number of threads.
"""
import math

import numpy as np
from numba import njit, prange

__all__ = ["collision_frequency_prefactor", "hcs_replicas", "gk_replicas", "replica_streams",
           "set_workers"]

_U53 = 1.0 / 9007199254740992.0


def collision_frequency_prefactor(dim):
    r""":math:`K_\nu` in :math:`\omega^* = K_\nu\langle|c_1-c_2|\rangle` (collisions per particle per :math:`1/\nu_0`).

    Parameters
    ----------
    dim : {2, 3}
        Spatial dimension [-].

    Returns
    -------
    float
        :math:`K_\nu = \sqrt2(d+2)\Gamma(d/2)/(8\Gamma((d+1)/2))` [-]; for a Maxwellian
        :math:`\omega^* = (d+2)/4` (5/4 in 3D).

    Notes
    -----
    A particle collides at the rate :math:`n\sigma^{d-1}\beta_1\langle|g|\rangle`,
    :math:`\beta_1 = \pi^{(d-1)/2}/\Gamma((d+1)/2)`; divided by
    :math:`\nu_0 = n\sigma^{d-1}v_0\,8\pi^{(d-1)/2}/(\sqrt2(d+2)\Gamma(d/2))` (``docs/theory.md``).
    """
    d = int(dim)
    return math.sqrt(2.0) * (d + 2) * math.gamma(d / 2) / (8.0 * math.gamma((d + 1) / 2))


def replica_streams(seed, replicas):
    """Independent xoshiro256** states (uint64, shape (replicas, 4)) from ``SeedSequence(seed)``."""
    st = np.random.SeedSequence([int(seed), 0x9E3779B9]).generate_state(4 * replicas, dtype=np.uint64)
    st = st.reshape(replicas, 4).copy()
    for r in range(replicas):
        if not st[r].any():
            st[r, 0] = np.uint64(1)
    return st


def set_workers(workers):
    """Set the numba thread count (``None``: all cores); returns the previous count."""
    import numba
    old = numba.get_num_threads()
    if workers is not None:
        numba.set_num_threads(max(1, min(int(workers), numba.config.NUMBA_NUM_THREADS)))
    return old


@njit(inline="always", cache=True)
def _next(s):
    s0 = s[0]
    s1 = s[1]
    s2 = s[2]
    s3 = s[3]
    r = s1 * np.uint64(5)
    r = ((r << np.uint64(7)) | (r >> np.uint64(57))) * np.uint64(9)
    t = s1 << np.uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = (s3 << np.uint64(45)) | (s3 >> np.uint64(19))
    s[0] = s0
    s[1] = s1
    s[2] = s2
    s[3] = s3
    return r


@njit(inline="always", cache=True)
def _xo(s0, s1, s2, s3):
    """xoshiro256** step on a state held in local variables: returns (output, new state)."""
    r = s1 * np.uint64(5)
    r = ((r << np.uint64(7)) | (r >> np.uint64(57))) * np.uint64(9)
    t = s1 << np.uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = (s3 << np.uint64(45)) | (s3 >> np.uint64(19))
    return r, s0, s1, s2, s3


@njit(inline="always", cache=True)
def _uniform(s):
    return float(_next(s) >> np.uint64(11)) * _U53


@njit(cache=True, fastmath={"reassoc", "nsz", "contract"})
def _renormalise(v):
    """Zero momentum, v0 = 1 (E = d N / 4); returns (m1, m2) the two largest speeds."""
    n, d = v.shape
    for k in range(d):
        m = 0.0
        for p in range(n):
            m += v[p, k]
        m /= n
        for p in range(n):
            v[p, k] -= m
    e = 0.0
    for p in range(n):
        for k in range(d):
            e += v[p, k] * v[p, k]
    lam = math.sqrt(0.5 * d * n / e)
    q1 = 0.0
    q2 = 0.0
    for p in range(n):
        s2 = 0.0
        for k in range(d):
            v[p, k] *= lam
            s2 += v[p, k] * v[p, k]
        if s2 > q2:
            if s2 > q1:
                q2 = q1
                q1 = s2
            else:
                q2 = s2
    return math.sqrt(q1), math.sqrt(q2)


@njit(inline="always", cache=True)
def _push(s, m1, m2):
    if s > m1:
        return s, m1
    if s > m2:
        return m1, s
    return m1, m2


@njit(inline="always", cache=True)
def _scatter(v, f, d, i, j, g2, s0, s1, s2, s3):
    """Apply the collision to an accepted pair (i, j) with |g|^2 = g2; returns ((g.sigma)^2, state).

    The xoshiro256** state (s0, s1, s2, s3) is passed and returned in local variables.
    3D: n uniform on the sphere by Marsaglia's method (a point (a, b) uniform in the unit disk,
    s = a^2 + b^2, n = (2a sqrt(1-s), 2b sqrt(1-s), 1-2s)); (g.sigma) sigma = (g - |g| n)/2.
    2D: sin(theta) uniform on (-1, 1), theta the angle between g and sigma.
    """
    if d == 3:
        gx = v[i, 0] - v[j, 0]
        gy = v[i, 1] - v[j, 1]
        gz = v[i, 2] - v[j, 2]
        gn = math.sqrt(g2)
        while True:
            r, s0, s1, s2, s3 = _xo(s0, s1, s2, s3)
            a = 2.0 * (float(r >> np.uint64(11)) * _U53) - 1.0
            r, s0, s1, s2, s3 = _xo(s0, s1, s2, s3)
            b = 2.0 * (float(r >> np.uint64(11)) * _U53) - 1.0
            q = a * a + b * b
            if q < 1.0:
                break
        w = 2.0 * gn * math.sqrt(1.0 - q)
        hx = 0.5 * (gx - w * a)
        hy = 0.5 * (gy - w * b)
        hz = 0.5 * (gz - gn * (1.0 - 2.0 * q))
        v[i, 0] -= f * hx
        v[i, 1] -= f * hy
        v[i, 2] -= f * hz
        v[j, 0] += f * hx
        v[j, 1] += f * hy
        v[j, 2] += f * hz
        return hx * hx + hy * hy + hz * hz, s0, s1, s2, s3
    gx = v[i, 0] - v[j, 0]
    gy = v[i, 1] - v[j, 1]
    r, s0, s1, s2, s3 = _xo(s0, s1, s2, s3)
    sn = 2.0 * (float(r >> np.uint64(11)) * _U53) - 1.0
    cc = 1.0 - sn * sn
    cs = sn * math.sqrt(cc)
    hx = cc * gx - cs * gy
    hy = cc * gy + cs * gx
    v[i, 0] -= f * hx
    v[i, 1] -= f * hy
    v[j, 0] += f * hx
    v[j, 1] += f * hy
    return cc * g2, s0, s1, s2, s3


@njit(inline="always", cache=True)
def _pair(st, n):
    """Uniform ordered pair i != j from one 64-bit draw (32 bits each, Lemire's multiply-shift)."""
    r = _next(st)
    i = np.int64(((r >> np.uint64(32)) * np.uint64(n)) >> np.uint64(32))
    j = np.int64(((r & np.uint64(0xFFFFFFFF)) * np.uint64(n - 1)) >> np.uint64(32))
    if j >= i:
        j += 1
    return i, j


@njit(inline="always", cache=True)
def _speed2(v, p, d):
    s2 = 0.0
    for k in range(d):
        s2 += v[p, k] * v[p, k]
    return s2


@njit(cache=True)
def _hcs_chunk(v, st, alpha, n_coll, m12, energy, acc):
    """Run until ``n_coll`` collisions; acc[0] += candidates, acc[1] += g_max (g.s)^2 / v0^3."""
    n, d = v.shape
    f = 0.5 * (1.0 + alpha)
    el = 0.25 * (1.0 - alpha * alpha)
    q1 = m12[0] * m12[0]   # squared speed bounds
    q2 = m12[1] * m12[1]
    gmax = m12[0] + m12[1]
    done = 0
    ncand = 0.0
    loss = 0.0
    e = energy[0]
    # the random state lives in registers during the rejection loop (same stream as _next)
    s0 = st[0]
    s1 = st[1]
    s2 = st[2]
    s3 = st[3]
    nu = np.uint64(n)
    nu1 = np.uint64(n - 1)
    lo = np.uint64(0xFFFFFFFF)
    sh = np.uint64(32)
    while done < n_coll:
        r, s0, s1, s2, s3 = _xo(s0, s1, s2, s3)
        i = np.int64(((r >> sh) * nu) >> sh)
        j = np.int64(((r & lo) * nu1) >> sh)
        if j >= i:
            j += 1
        r, s0, s1, s2, s3 = _xo(s0, s1, s2, s3)
        u = float(r >> np.uint64(11)) * _U53 * gmax
        ncand += 1.0
        if d == 3:
            x = v[i, 0] - v[j, 0]
            y = v[i, 1] - v[j, 1]
            z = v[i, 2] - v[j, 2]
            g2 = x * x + y * y + z * z
        else:
            x = v[i, 0] - v[j, 0]
            y = v[i, 1] - v[j, 1]
            g2 = x * x + y * y
        if u * u >= g2:
            continue
        gs2, s0, s1, s2, s3 = _scatter(v, f, d, i, j, g2, s0, s1, s2, s3)
        done += 1
        x0 = 4.0 * e / (d * n)
        loss += gmax * gs2 / (x0 * math.sqrt(x0))
        e -= el * gs2
        a = _speed2(v, i, d)
        b = _speed2(v, j, d)
        if a > q2 or b > q2:
            q1, q2 = _push(a, q1, q2)
            q1, q2 = _push(b, q1, q2)
            gmax = math.sqrt(q1) + math.sqrt(q2)
    st[0] = s0
    st[1] = s1
    st[2] = s2
    st[3] = s3
    m12[0] = math.sqrt(q1)
    m12[1] = math.sqrt(q2)
    energy[0] = e
    acc[0] += ncand
    acc[1] += loss


#: LLVM may reorder these sums (vectorised reductions); they are deterministic for a given input.
_REDUCE = {"reassoc", "nsz", "contract"}


@njit(cache=True, fastmath=_REDUCE)
def _squares(v, c2):
    """One pass: c2[p] = |v_p|^2; returns (sum c2, sum c2^2, sum c2^3)."""
    n, d = v.shape
    t1 = 0.0
    t2 = 0.0
    t3 = 0.0
    if d == 3:
        for p in range(n):
            s = v[p, 0] * v[p, 0] + v[p, 1] * v[p, 1] + v[p, 2] * v[p, 2]
            c2[p] = s
            t1 += s
            t2 += s * s
            t3 += s * s * s
    else:
        for p in range(n):
            s = v[p, 0] * v[p, 0] + v[p, 1] * v[p, 1]
            c2[p] = s
            t1 += s
            t2 += s * s
            t3 += s * s * s
    return t1, t2, t3


@njit(cache=True, fastmath=_REDUCE)
def _center(v):
    """Subtract the mean velocity (zero momentum).

    The collisions conserve momentum, but the rounding errors of every collision add to it and,
    unlike the thermal motion, it does not cool: without this, a cooling gas rescaled again and
    again ends up with all its energy in a common drift and stops colliding.
    """
    n, d = v.shape
    for k in range(d):
        m = 0.0
        for p in range(n):
            m += v[p, k]
        m /= n
        for p in range(n):
            v[p, k] -= m


@njit(cache=True)
def _top2(c2):
    """The two largest entries (q1 >= q2) of c2."""
    q1 = 0.0
    q2 = 0.0
    for p in range(c2.shape[0]):
        s = c2[p]
        if s > q2:
            if s > q1:
                q2 = q1
                q1 = s
            else:
                q2 = s
    return q1, q2


@njit(cache=True)
def _pow2_rescale(v, c2, t1):
    """Multiply v (and c2 = |v|^2) by the power of two that brings v0^2 = 2 t1/(dN) back into [1/2, 2].

    ``t1`` is the sum of c2. Scaling by 2^k is exact in floating point, so the chain does not change;
    returns 2^k (1.0 when v0^2 was already in range and nothing was done).
    """
    n, d = v.shape
    x0 = 2.0 * t1 / (d * n)
    if 0.5 <= x0 <= 2.0:
        return 1.0
    lam = math.ldexp(1.0, -int(round(0.5 * math.log2(x0))))
    for p in range(n):
        for q in range(d):
            v[p, q] *= lam
        c2[p] *= lam * lam
    return lam


@njit(cache=True)
def _refresh(v, c2, m12, energy):
    r"""Exact energy and speed bounds from the velocities, rescaled by a power of two if needed.

    Sets ``energy[0]`` = :math:`E = \sum_p v_p^2/2` and ``m12`` = the two largest speeds (exact), and
    multiplies the stored velocities by :math:`2^k` (exact in floating point, so the chain does not
    change) when :math:`v_0^2 = 4E/(dN)` has left [1/2, 2] (the cooling gas would otherwise drift
    towards underflow), after zeroing the momentum (:func:`_center`).  Returns
    (:math:`\sum c^4`, :math:`\sum c^6`) over the particles in units of the current :math:`v_0`,
    and leaves :math:`|v_p|^2` in ``c2``.
    """
    n, d = v.shape
    _center(v)
    t1, t2, t3 = _squares(v, c2)
    lam2 = _pow2_rescale(v, c2, t1) ** 2
    t1 *= lam2
    t2 *= lam2 * lam2
    t3 *= lam2 * lam2 * lam2
    x0 = 2.0 * t1 / (d * n)
    q1, q2 = _top2(c2)
    m12[0] = math.sqrt(q1)
    m12[1] = math.sqrt(q2)
    energy[0] = 0.5 * t1
    return t2 / (x0 * x0), t3 / (x0 * x0 * x0)


@njit(cache=True, fastmath=_REDUCE)
def _pair_g3(v, x0):
    """Mean of |c_a - c_b|^3 over the two fixed pairings (p, p + N/2) and (2p, 2p + 1), p < N/2."""
    n, d = v.shape
    half = n // 2
    g3 = 0.0
    if d == 3:
        for p in range(half):
            x = v[p, 0] - v[p + half, 0]
            y = v[p, 1] - v[p + half, 1]
            z = v[p, 2] - v[p + half, 2]
            gg = x * x + y * y + z * z
            x = v[2 * p, 0] - v[2 * p + 1, 0]
            y = v[2 * p, 1] - v[2 * p + 1, 1]
            z = v[2 * p, 2] - v[2 * p + 1, 2]
            hh = x * x + y * y + z * z
            g3 += gg * math.sqrt(gg) + hh * math.sqrt(hh)
    else:
        for p in range(half):
            x = v[p, 0] - v[p + half, 0]
            y = v[p, 1] - v[p + half, 1]
            gg = x * x + y * y
            x = v[2 * p, 0] - v[2 * p + 1, 0]
            y = v[2 * p, 1] - v[2 * p + 1, 1]
            hh = x * x + y * y
            g3 += gg * math.sqrt(gg) + hh * math.sqrt(hh)
    return g3 / (half * x0 * math.sqrt(x0))


@njit(cache=True, fastmath=_REDUCE)
def _speed_histogram(c2, x0, dc, hist, work):
    """hist[b] += number of particles with speed c = |v|/v0 in [b dc, (b + 1) dc); ``work``: scratch (4, bins)."""
    n = c2.shape[0]
    nb = hist.shape[0]
    scale = 1.0 / (x0 * dc * dc)
    for p in range(n):
        c2[p] = math.sqrt(c2[p] * scale)      # vectorised; c2 now holds c / dc
    work[:] = 0.0
    m = n - n % 4
    for p in range(0, m, 4):                  # four interleaved counts: no store-to-load chain
        for q in range(4):
            b = int(c2[p + q])
            if b < nb:
                work[q, b] += 1.0
    for p in range(m, n):
        b = int(c2[p])
        if b < nb:
            work[0, b] += 1.0
    for b in range(nb):
        hist[b] += work[0, b] + work[1, b] + work[2, b] + work[3, b]


@njit(cache=True)
def _hcs_replica(v, st, alpha, burn_coll, meas_coll, chunk, dc, out, hist):
    """One replica: burn-in, then measurement every ``chunk`` collisions.

    out += [n_samples, sum <c^4>, sum <c^6>, sum <|c1-c2|^3>(two pairings), candidates,
            sum g_max (g.s)^2/v0^3, measured collisions, burn-in collisions]
    (accumulated, so a run can be split into several calls with ``burn_coll = 0`` after the first).
    At every sample the energy and the speed bounds are recomputed exactly (:func:`_refresh`);
    on entry and on return the velocities are renormalised to zero momentum and v0 = 1.
    """
    n, d = v.shape
    c2 = np.empty(n)
    work = np.empty((4, hist.shape[0]))
    m12 = np.zeros(2)
    energy = np.zeros(1)
    acc = np.zeros(2)
    m12[0], m12[1] = _renormalise(v)
    energy[0] = 0.25 * d * n
    left = burn_coll
    while left > 0:
        k = min(chunk, left)
        _hcs_chunk(v, st, alpha, k, m12, energy, acc)
        left -= k
        out[7] += k
        _refresh(v, c2, m12, energy)
    acc[0] = 0.0
    acc[1] = 0.0
    left = meas_coll
    while left > 0:
        k = min(chunk, left)
        _hcs_chunk(v, st, alpha, k, m12, energy, acc)
        left -= k
        out[6] += k
        s4, s6 = _refresh(v, c2, m12, energy)
        x0 = 4.0 * energy[0] / (d * n)
        _speed_histogram(c2, x0, dc, hist, work)
        out[0] += 1.0
        out[1] += s4 / n
        out[2] += s6 / n
        out[3] += _pair_g3(v, x0)
    out[4] += acc[0]
    out[5] += acc[1]
    _renormalise(v)


@njit(parallel=True, cache=True)
def hcs_replicas(v, st, alpha, burn_coll, meas_coll, chunk, dc, out, hist):
    """All replicas in parallel (``prange``): v (R, N, d), st (R, 4), out (R, 8), hist (R, bins).

    ``burn_coll``, ``meas_coll`` and ``chunk`` are numbers of collisions per replica (not per
    particle); see :func:`_hcs_replica` for the accumulators.
    """
    for r in prange(v.shape[0]):
        _hcs_replica(v[r], st[r], alpha, burn_coll, meas_coll, chunk, dc, out[r], hist[r])


# ---------------------------------------------------------------------------------------------
# Green-Kubo: totals of the flux basis functions, kept up to date collision by collision.
#
# Columns of a particle's contribution row (velocity c in stored units, x = c^2):
#   tensor  D_ab(c) x^m,  m = 0..K-1, components (xx, yy, [zz], xy, [xz, yz])   -> K * nt
#   vector  c_a x^m,      m = 1..K                                               -> K * d
# Degrees (for scaling by v0): tensor 2 + 2m, vector 1 + 2m.  The one-particle moments
# <x^m>, m = 1..2K+1, are not totals: they are measured at every refresh (_moments).
# ---------------------------------------------------------------------------------------------

@njit(cache=True)
def _recompute(v, K, tot, soa):
    """tot = the totals of all particles, from scratch (``soa``: scratch of shape (3, N))."""
    n, d = v.shape
    for p in range(n):
        for k in range(d):
            soa[k, p] = v[p, k]
    for c in range(tot.shape[0]):
        tot[c] = 0.0
    _fold(tot, K, d, soa[0], soa[1], soa[2], n, 1.0)


#: Logged velocities (per list: new / old) after which the log is folded into the totals.
_LOG = 1024


@njit(inline="always", cache=True)
def _powi(x, m):
    """x**m for m = 0..4 (the basis has K <= 4) by multiplications."""
    if m == 0:
        return 1.0
    if m == 1:
        return x
    if m == 2:
        return x * x
    if m == 3:
        return x * x * x
    return (x * x) * (x * x)


@njit(cache=True, fastmath=_REDUCE)
def _fold(tot, K, d, bx, by, bz, nb, sign):
    """tot += sign * (sum over the logged velocities (bx, by, bz)[:nb] of every basis column).

    The velocities of the particles that collided are logged (old ones in one list, new ones in
    the other) and folded into the totals in batches: the same sums as updating collision by
    collision, in loops over contiguous velocities that the compiler vectorises (one loop per
    power m, with no stores but the sums).
    """
    nt = 3 if d == 2 else 6
    for m in range(K):
        t0 = 0.0
        t1 = 0.0
        t2 = 0.0
        t3 = 0.0
        t4 = 0.0
        t5 = 0.0
        u0 = 0.0
        u1 = 0.0
        u2 = 0.0
        if d == 3:
            for k in range(nb):
                ax = bx[k]
                ay = by[k]
                az = bz[k]
                x = ax * ax + ay * ay + az * az
                w = _powi(x, m)
                tr = x * (1.0 / 3.0)
                t0 += w * (ax * ax - tr)
                t1 += w * (ay * ay - tr)
                t2 += w * (az * az - tr)
                t3 += w * (ax * ay)
                t4 += w * (ax * az)
                t5 += w * (ay * az)
                w *= x
                u0 += w * ax
                u1 += w * ay
                u2 += w * az
            c = m * nt
            tot[c] += sign * t0
            tot[c + 1] += sign * t1
            tot[c + 2] += sign * t2
            tot[c + 3] += sign * t3
            tot[c + 4] += sign * t4
            tot[c + 5] += sign * t5
        else:
            for k in range(nb):
                ax = bx[k]
                ay = by[k]
                x = ax * ax + ay * ay
                w = _powi(x, m)
                tr = 0.5 * x
                t0 += w * (ax * ax - tr)
                t1 += w * (ay * ay - tr)
                t2 += w * (ax * ay)
                w *= x
                u0 += w * ax
                u1 += w * ay
            c = m * nt
            tot[c] += sign * t0
            tot[c + 1] += sign * t1
            tot[c + 2] += sign * t2
        c = K * nt + m * d
        tot[c] += sign * u0
        tot[c + 1] += sign * u1
        if d == 3:
            tot[c + 2] += sign * u2


@njit(cache=True)
def _fold_log(tot, K, d, lognew, logold, nlog):
    """Fold both logs (new velocities +, old ones -) into the totals; returns 0 (the new log length)."""
    if nlog > 0:
        _fold(tot, K, d, lognew[0], lognew[1], lognew[2], nlog, 1.0)
        _fold(tot, K, d, logold[0], logold[1], logold[2], nlog, -1.0)
    return 0


@njit(cache=True, fastmath=_REDUCE)
def _moments(c2, x0, out):
    """out[m] += <(c^2/x0)^(m+1)> over the particles, m = 0 .. len(out) - 1 (c2 is overwritten)."""
    n = c2.shape[0]
    inv = 1.0 / x0
    for p in range(n):
        c2[p] *= inv
    pw = c2.copy()
    for m in range(out.shape[0]):
        t = 0.0
        for p in range(n):
            t += pw[p]
        out[m] += t / n
        for p in range(n):
            pw[p] *= c2[p]


#: Refreshes of the bounds between two full renormalisations (momentum, v0 = 1, totals recomputed)
#: at the latest.
_FULL_EVERY = 16


@njit(cache=True)
def _lag_products(prod, ring2, a, row, u, top):
    """prod[row[q], s] += a[q] * ring2[q, u + s] for s < top (column u + s of ring2: the sample s steps back).

    Consecutive q share an output row, which stays in the L1 cache while ring2 is streamed once.
    """
    for q in range(a.shape[0]):
        aq = a[q]
        pq = prod[row[q], :top]
        rq = ring2[q, u:u + top]
        for s in range(top):
            pq[s] += aq * rq[s]


@njit(cache=True, fastmath=_REDUCE)
def _gk_replica(v, st, alpha, K, burn_tau, run_tau, dt, renorm_tau, cnt, ctens, cvec, mtens, mvec,
                scal, info):
    """One replica of the Green-Kubo run (see :func:`gk_replicas`)."""
    n, d = v.shape
    nt = 3 if d == 2 else 6
    L = ctens.shape[1]
    ncol = K * nt + K * d
    Q = K * (nt + d)
    f = 0.5 * (1.0 + alpha)
    el = 0.25 * (1.0 - alpha * alpha)
    kn = math.sqrt(2.0) * (d + 2) * math.gamma(d / 2) / (8.0 * math.gamma((d + 1) / 2))
    tot = np.zeros(ncol)
    cur = np.zeros(ncol)
    # velocities of the colliding particles after (lognew) and before (logold) each collision,
    # folded into tot before every use of it (samples, rescaling, recompute) and when full
    lognew = np.zeros((3, _LOG))
    logold = np.zeros((3, _LOG))
    nlog = 0
    c2 = np.empty(n)
    msum = np.zeros(2 * K + 1)   # sums of the one-particle moments <c^2(m+1)> over the refreshes
    nmom = 0
    m12 = np.zeros(2)
    energy = np.zeros(1)
    # time-origin variables of the last L samples, each stored twice (columns L - 1 - t % L and
    # 2L - 1 - t % L) so that the samples 0, 1, .., L - 1 steps back are contiguous (see _lag_products)
    ring2 = np.zeros((Q, 2 * L))
    # prod[2k] (tensor) and prod[2k + 1] (vector): the lag sums for basis function k
    prod = np.zeros((2 * K, L))
    row = np.empty(Q, np.int64)
    for k in range(K):
        for c in range(nt + d):
            row[k * (nt + d) + c] = 2 * k + (1 if c >= nt else 0)
    a = np.zeros(Q)
    # weight of a tensor component in the full contraction D:X (off-diagonal counted twice)
    wt = np.ones(nt)
    if d == 3:
        wt[3] = 2.0
        wt[4] = 2.0
        wt[5] = 2.0
    else:
        wt[2] = 2.0
    soa = np.empty((3, n))
    if d == 2:
        soa[2, :] = 0.0
    m1, m2 = _renormalise(v)
    e = 0.25 * d * n
    _recompute(v, K, tot, soa)
    tau = 0.0
    t_next_renorm = renorm_tau
    t_next_sample = burn_tau
    t_end = burn_tau + run_tau
    ns = 0
    nrefresh = 0
    ncoll = 0.0
    ncand = 0.0
    dlne = 0.0
    s0 = st[0]
    s1 = st[1]
    s2 = st[2]
    s3 = st[3]
    nu = np.uint64(n)
    nu1 = np.uint64(n - 1)
    lo = np.uint64(0xFFFFFFFF)
    sh = np.uint64(32)
    q1 = m1 * m1   # squared speed bounds (sqrt only when they change)
    q2 = m2 * m2
    gmax = m1 + m2
    # scaled time per candidate: dtau = 2 v0 / (N K_nu g_max), v0 = (4E/(dN))^(1/2)
    cdt = 2.0 * math.sqrt(4.0 / (d * n)) / (n * kn)
    while True:
        dtau = cdt * math.sqrt(e) / gmax
        t_event = min(t_next_sample, t_next_renorm)
        accepted = False
        i = 0
        j = 0
        g2 = 0.0
        while tau < t_event:
            tau += dtau
            r, s0, s1, s2, s3 = _xo(s0, s1, s2, s3)
            i = np.int64(((r >> sh) * nu) >> sh)
            j = np.int64(((r & lo) * nu1) >> sh)
            if j >= i:
                j += 1
            r, s0, s1, s2, s3 = _xo(s0, s1, s2, s3)
            u = float(r >> np.uint64(11)) * _U53 * gmax
            ncand += 1.0
            if d == 3:
                x = v[i, 0] - v[j, 0]
                y = v[i, 1] - v[j, 1]
                z = v[i, 2] - v[j, 2]
                g2 = x * x + y * y + z * z
            else:
                x = v[i, 0] - v[j, 0]
                y = v[i, 1] - v[j, 1]
                g2 = x * x + y * y
            if u * u < g2:
                accepted = True
                break
        if accepted:
            if nlog + 2 > _LOG:
                nlog = _fold_log(tot, K, d, lognew, logold, nlog)
            for k in range(d):
                logold[k, nlog] = v[i, k]
                logold[k, nlog + 1] = v[j, k]
            gs2, s0, s1, s2, s3 = _scatter(v, f, d, i, j, g2, s0, s1, s2, s3)
            sa = 0.0
            sb = 0.0
            for k in range(d):
                lognew[k, nlog] = v[i, k]
                lognew[k, nlog + 1] = v[j, k]
                sa += v[i, k] * v[i, k]
                sb += v[j, k] * v[j, k]
            nlog += 2
            de = el * gs2
            if tau > burn_tau:
                dlne += de / e
                ncoll += 1.0
            e -= de
            if sa > q2 or sb > q2:
                q1, q2 = _push(sa, q1, q2)
                q1, q2 = _push(sb, q1, q2)
                gmax = math.sqrt(q1) + math.sqrt(q2)
            continue
        if tau >= t_next_sample:
            if tau >= t_end:
                break
            nlog = _fold_log(tot, K, d, lognew, logold, nlog)
            # totals in units of the current v0
            inv = 1.0 / math.sqrt(4.0 * e / (d * n))
            col = 0
            sc = inv * inv
            for m in range(K):
                for c in range(nt):
                    cur[col + c] = tot[col + c] * sc
                col += nt
                sc *= inv * inv
            sc = inv ** 3
            for m in range(K):
                for k in range(d):
                    cur[col + k] = tot[col + k] * sc
                col += d
                sc *= inv * inv
            # time-origin variables X (tensor k, vector k) and the weighted observables (tensor m = 0,
            # vector m = 1), laid out alike: block k = [tensor components, vector components]
            u = L - 1 - ns % L
            for k in range(K):
                for c in range(nt):
                    xk = cur[k * nt + c]
                    ring2[k * (nt + d) + c, u] = xk
                    ring2[k * (nt + d) + c, u + L] = xk
                    a[k * (nt + d) + c] = wt[c] * cur[c]
                for c in range(d):
                    xk = cur[K * nt + k * d + c]
                    ring2[k * (nt + d) + nt + c, u] = xk
                    ring2[k * (nt + d) + nt + c, u + L] = xk
                    a[k * (nt + d) + nt + c] = cur[K * nt + c]
            # correlations <Psi(t) X_k(t - s)> for the lags s that have a time origin
            _lag_products(prod, ring2, a, row, u, min(ns + 1, L))
            # equal-time matrices (total, self and distinct parts together)
            for pp in range(K):
                for k in range(K):
                    acc = 0.0
                    for c in range(nt):
                        acc += wt[c] * cur[pp * nt + c] * cur[k * nt + c]
                    mtens[pp, k] += acc
                    acc = 0.0
                    for c in range(d):
                        acc += cur[K * nt + pp * d + c] * cur[K * nt + k * d + c]
                    mvec[pp, k] += acc
            ns += 1
            t_next_sample = burn_tau + ns * dt
        if tau >= t_next_renorm:
            nlog = _fold_log(tot, K, d, lognew, logold, nlog)
            nrefresh += 1
            # exact energy and speed bounds; when v0 has drifted out of [1/sqrt2, sqrt2] (and every
            # _FULL_EVERY refreshes) renormalise and recompute the totals from scratch: rescaling
            # them instead would also rescale the rounding errors of the updates made at the
            # larger speeds of the earlier, hotter gas, and those grow with every cooling cycle
            t1, t2, t3 = _squares(v, c2)
            x0 = 2.0 * t1 / (d * n)
            if x0 < 0.5 or x0 > 2.0 or nrefresh % _FULL_EVERY == 0:
                _renormalise(v)
                _recompute(v, K, tot, soa)
                t1, t2, t3 = _squares(v, c2)
                x0 = 2.0 * t1 / (d * n)
            q1, q2 = _top2(c2)
            e = 0.5 * t1
            if tau > burn_tau:
                _moments(c2, x0, msum)
                nmom += 1
            gmax = math.sqrt(q1) + math.sqrt(q2)
            t_next_renorm += renorm_tau
    st[0] = s0
    st[1] = s1
    st[2] = s2
    st[3] = s3
    # moments: the refreshes after burn-in and the final state, recorded as ns samples of their mean
    t1, t2, t3 = _squares(v, c2)
    _moments(c2, 2.0 * t1 / (d * n), msum)
    nmom += 1
    for m in range(2 * K + 1):
        scal[m] += msum[m] / nmom * ns
    for s in range(L):
        cnt[s] += max(0, ns - s)
        for k in range(K):
            ctens[k, s] += prod[2 * k, s]
            cvec[k, s] += prod[2 * k + 1, s]
    info[0] = ns
    info[1] = ncoll
    info[2] = ncand
    info[3] = tau
    info[4] = dlne
    # self-check: the totals kept up to date against the totals recomputed from the velocities
    nlog = _fold_log(tot, K, d, lognew, logold, nlog)
    chk = np.zeros(ncol)
    _recompute(v, K, chk, soa)
    dev = 0.0
    for c in range(ncol):
        dev = max(dev, abs(tot[c] - chk[c]) / (abs(chk[c]) + 1.0))
    info[5] = dev


@njit(parallel=True, cache=True)
def gk_replicas(v, st, alpha, K, burn_tau, run_tau, dt, renorm_tau, cnt, ctens, cvec, mtens, mvec,
                scal, info):
    r"""Green-Kubo accumulators of all replicas in parallel (``prange`` over replicas).

    Per replica r (first index of every array): ``cnt[r, s]`` number of time origins at lag s;
    ``ctens[r, k, s]`` sum of :math:`\sum_{ab}\Psi_{ab}(t)X^{(k)}_{ab}(t-s\,dt)` with
    :math:`\Psi = \sum_n D(c_n)` and :math:`X^{(k)} = \sum_n D(c_n)c_n^{2k}`; ``cvec[r, k, s]``
    the same for :math:`\Psi = \sum_n c_n^2c_n` and :math:`X^{(k)} = \sum_n c_n c_n^{2(k+1)}`;
    ``mtens``, ``mvec`` (R, K, K) sums of the equal-time products of the basis totals;
    ``scal[r, m]`` (m = 0..2K) the number of samples times the run average of
    :math:`\langle c^{2(m+1)}\rangle` (measured at every refresh, every ``renorm_tau``, and at the end);
    ``info[r]`` = (samples, collisions after burn-in, candidates, final tau, sum of the relative
    energy losses :math:`\Delta E/E` after burn-in, so that :math:`\zeta^* = \sum\Delta E/E / \tau_{run}`,
    largest deviation of the totals kept up to date from the totals recomputed at the end, relative to
    1 + their size).  Velocities c are in units of the current :math:`v_0`; times in units of the
    current :math:`1/\nu_0`.

    Per collision the velocities of the two particles before and after are logged; the log is folded
    into the totals (:func:`_fold`) before every sample and refresh and whenever it is full.  Every
    ``renorm_tau`` the energy and the speed bounds are recomputed exactly, and when :math:`v_0` has left
    :math:`[2^{-1/2}, 2^{1/2}]` (and at least every ``_FULL_EVERY`` refreshes) the velocities are
    renormalised to zero momentum and :math:`v_0 = 1` and the totals recomputed from scratch.
    """
    for r in prange(v.shape[0]):
        _gk_replica(v[r], st[r], alpha, K, burn_tau, run_tau, dt, renorm_tau, cnt[r], ctens[r], cvec[r],
                    mtens[r], mvec[r], scal[r], info[r])
