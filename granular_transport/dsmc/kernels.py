r"""Compiled (numba) DSMC of the homogeneous cooling state: the collision chain and the HCS loop.

Importing this module imports numba; :mod:`granular_transport.dsmc.homogeneous` and
:mod:`granular_transport.dsmc.green_kubo` import it only inside the functions that use the
``"numba"`` backend, so ``import granular_transport`` never needs numba.

The algorithm is the one of the numpy ``"sequential"`` scheme (``docs/dsmc.md`` section 1), run
one candidate at a time, which is the Bird/Kac chain itself:

- a candidate pair (i, j) is drawn uniformly and accepted with probability :math:`|g|/g_{\max}`
  (:func:`draw_pair`, :func:`pair_g2`);
- :math:`\hat\sigma` is drawn on the hemisphere :math:`g\cdot\hat\sigma>0` with weight
  :math:`g\cdot\hat\sigma` (3D: :math:`(g\cdot\hat\sigma)\hat\sigma = (g-|g|n)/2` with n uniform on
  the sphere; 2D: :math:`\sin\theta` uniform on (-1, 1)), from a buffer of directions drawn in
  batches (:func:`fill_directions`);
- :math:`v_i' = v_i - \frac{1+\alpha}{2}(g\cdot\hat\sigma)\hat\sigma`,
  :math:`v_j' = v_j + \frac{1+\alpha}{2}(g\cdot\hat\sigma)\hat\sigma` (:func:`collide`).

The majorant is :math:`g_{\max} = m_1 + m_2`, where :math:`m_1 \ge m_2` are running upper bounds
of the two largest speeds (every speed is :math:`\le m_1` and all but at most one are
:math:`\le m_2`, so :math:`|g| \le |v_i| + |v_j| \le g_{\max}`: no collision is ever clipped).
They are updated after every collision (:func:`push`) and recomputed exactly at every refresh
(:func:`top2`; every sample of the HCS run, every ``renorm_tau`` of the Green-Kubo run).

Rescaling to constant temperature is exact and continuous: the velocities are stored in
arbitrary units, the kinetic energy is tracked through the collisions, and every observable is
taken in units of the current :math:`v_0 = (4E/(dN))^{1/2}`. The scaled time :math:`\tau`
(unit :math:`1/\nu_0` of the current temperature) advances by
:math:`\Delta\tau = 2 v_0/(N K_\nu g_{\max})` per candidate, with
:math:`K_\nu = \sqrt2(d+2)\Gamma(d/2)/(8\Gamma((d+1)/2))` the collision frequency per particle
in units of :math:`\nu_0` per unit :math:`\langle|c_1-c_2|\rangle` (:func:`collision_frequency_prefactor`).
Rounding adds to the momentum and, unlike the thermal motion, it does not cool, so it is set back
to zero regularly (:func:`center`), and the velocities are multiplied by the power of two (exact)
that brings :math:`v_0^2` back into [1/2, 2] when it has left it (:func:`pow2_rescale`): in the HCS
run at every sample; in the Green-Kubo run (:mod:`granular_transport.dsmc.gk_kernels`) when
:math:`v_0^2` has left [1/2, 2] and at least every few refreshes, with its flux totals recomputed
from scratch.  Both are changes of units only.

This module holds the chain's building blocks, used by both loops (public names), and the HCS
loop with its measurements (:func:`hcs_replicas`).  Speed: every pass over the particles runs over
contiguous memory (flat views of the velocities, one-pass reductions); what remains per collision
is the chain itself, about 4-5 candidates of a few ns each and the collision (``docs/dsmc.md`` 4).

Reproducibility: the arithmetic that feeds the chain (the collisions, the energy and time step,
the centring and the rescalings) is compiled without fast-math flags and its sums are taken in a
fixed order (:func:`center`, :func:`squares`), so a seed gives the same chain bit for bit whether
the kernels were just compiled or loaded from numba's cache, and the same chain as this code run
by the Python interpreter (``NUMBA_DISABLE_JIT=1``).  Fused multiply-adds and reassociated
(vectorised) sums are allowed only in measurements (:data:`REDUCE`), where they change nothing
but the last bits of a measured value.

Random numbers: xoshiro256** (Blackman & Vigna 2018), one independent stream per replica,
seeded from :class:`numpy.random.SeedSequence`. A replica is processed by one thread from
start to end, so the results do not depend on the number of threads.
"""
import math

import numpy as np
from numba import njit, prange

__all__ = ["collision_frequency_prefactor", "hcs_replicas", "replica_streams", "set_workers",
           # building blocks of the collision chain, shared with gk_kernels
           "REDUCE", "NDIR", "xo", "u01", "draw_pair", "pair_g2", "fill_directions", "collide", "push", "speed2",
           "center", "squares", "top2", "pow2_rescale", "renormalise"]

U53 = 1.0 / 9007199254740992.0

#: Fast-math flags of the measurement passes: LLVM may reorder their sums (vectorised reductions) and fuse
#: multiply-adds, which it may do differently where it inlines them; never used on what feeds the chain.
REDUCE = {"reassoc", "nsz", "contract"}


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
def xo(s0, s1, s2, s3):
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
def u01(r):
    """Uniform float in [0, 1) from the top 53 bits of a 64-bit draw."""
    return float(r >> np.uint64(11)) * U53


#: Collision directions drawn per refill of a replica's direction buffer (:func:`fill_directions`).
NDIR = 256


@njit(inline="always", cache=True)
def _momentum(w, n, d):
    """Mean velocity (mx, my, mz) of the flat velocities ``w`` (mz = 0 in 2D), summed in a fixed order.

    Four partial sums over the particle index mod 4, then (s0 + s1) + (s2 + s3), then the
    remainder: not a reassociated (fast-math) reduction, whose rounding may depend on how the
    caller is compiled, since the mean feeds the collision chain.
    """
    m = n - n % 4
    x0 = x1 = x2 = x3 = 0.0
    y0 = y1 = y2 = y3 = 0.0
    z0 = z1 = z2 = z3 = 0.0
    if d == 3:
        for p in range(0, 3 * m, 12):
            x0 += w[p]
            y0 += w[p + 1]
            z0 += w[p + 2]
            x1 += w[p + 3]
            y1 += w[p + 4]
            z1 += w[p + 5]
            x2 += w[p + 6]
            y2 += w[p + 7]
            z2 += w[p + 8]
            x3 += w[p + 9]
            y3 += w[p + 10]
            z3 += w[p + 11]
    else:
        for p in range(0, 2 * m, 8):
            x0 += w[p]
            y0 += w[p + 1]
            x1 += w[p + 2]
            y1 += w[p + 3]
            x2 += w[p + 4]
            y2 += w[p + 5]
            x3 += w[p + 6]
            y3 += w[p + 7]
    mx = (x0 + x1) + (x2 + x3)
    my = (y0 + y1) + (y2 + y3)
    mz = (z0 + z1) + (z2 + z3)
    for p in range(m, n):
        mx += w[d * p]
        my += w[d * p + 1]
        if d == 3:
            mz += w[3 * p + 2]
    return mx / n, my / n, mz / n


@njit(cache=True)
def center(v):
    """Subtract the mean velocity (zero momentum; the mean from :func:`_momentum`).

    The collisions conserve momentum, but the rounding errors of every collision add to it and,
    unlike the thermal motion, it does not cool: without this, a cooling gas rescaled again and
    again ends up with all its energy in a common drift and stops colliding.  (The loops run over
    the flat, contiguous view of ``v``.)
    """
    n, d = v.shape
    w = v.reshape(n * d)
    mx, my, mz = _momentum(w, n, d)
    if d == 3:
        for p in range(n):
            w[3 * p] -= mx
            w[3 * p + 1] -= my
            w[3 * p + 2] -= mz
    else:
        for p in range(n):
            w[2 * p] -= mx
            w[2 * p + 1] -= my


@njit(cache=True)
def renormalise(v, c2):
    """Zero momentum and v0 = 1 (E = d N / 4); leaves |v_p|^2 in c2 and returns (m1, m2), the two largest speeds."""
    n, d = v.shape
    center(v)
    lam = math.sqrt(0.5 * d * n / squares(v, c2))
    w = v.reshape(n * d)
    for p in range(n * d):
        w[p] *= lam
    _squares_into(w, c2, n, d)
    q1, q2 = top2(c2)
    return math.sqrt(q1), math.sqrt(q2)


@njit(cache=True)
def fill_directions(dirs, d, s0, s1, s2, s3):
    r"""Refill ``dirs`` (shape (3, NDIR)) with independent collision directions; returns the new stream state.

    3D: unit vectors n uniform on the sphere by Marsaglia's method (a point (a, b) uniform in the
    unit disk, q = a^2 + b^2, n = (2a\sqrt{1-q}, 2b\sqrt{1-q}, 1-2q)), rows (n_x, n_y, n_z).
    2D: :math:`\sin\theta` uniform on (-1, 1), rows (:math:`\cos^2\theta`,
    :math:`\sin\theta\cos\theta`, unused).  Drawing them in batches keeps the rejection of
    Marsaglia's method (a kept draw is written over when the next one is rejected, no branch) and
    the square root out of the collision loop.
    """
    nb = dirs.shape[1]
    m = 0
    if d == 3:
        while m < nb:
            r, s0, s1, s2, s3 = xo(s0, s1, s2, s3)
            a = 2.0 * u01(r) - 1.0
            r, s0, s1, s2, s3 = xo(s0, s1, s2, s3)
            b = 2.0 * u01(r) - 1.0
            q = a * a + b * b
            w = 2.0 * math.sqrt(abs(1.0 - q))
            dirs[0, m] = w * a
            dirs[1, m] = w * b
            dirs[2, m] = 1.0 - 2.0 * q
            m += 1 if q < 1.0 else 0
    else:
        for m in range(nb):
            r, s0, s1, s2, s3 = xo(s0, s1, s2, s3)
            sn = 2.0 * u01(r) - 1.0
            cc = 1.0 - sn * sn
            dirs[0, m] = cc
            dirs[1, m] = sn * math.sqrt(cc)
    return s0, s1, s2, s3


@njit(inline="always", cache=True)
def draw_pair(s0, s1, s2, s3, nu, nu1):
    """Uniform ordered pair i != j (32 bits each, Lemire's multiply-shift) and a uniform u in [0, 1): two draws."""
    r, s0, s1, s2, s3 = xo(s0, s1, s2, s3)
    i = np.int64(((r >> np.uint64(32)) * nu) >> np.uint64(32))
    j = np.int64(((r & np.uint64(0xFFFFFFFF)) * nu1) >> np.uint64(32))
    if j >= i:
        j += 1
    r, s0, s1, s2, s3 = xo(s0, s1, s2, s3)
    return i, j, u01(r), s0, s1, s2, s3


@njit(inline="always", cache=True)
def pair_g2(v, d, i, j):
    """|v_i - v_j|^2."""
    x = v[i, 0] - v[j, 0]
    y = v[i, 1] - v[j, 1]
    if d == 3:
        z = v[i, 2] - v[j, 2]
        return x * x + y * y + z * z
    return x * x + y * y


@njit(inline="always", cache=True)
def push(s, m1, m2):
    if s > m1:
        return s, m1
    if s > m2:
        return m1, s
    return m1, m2


@njit(inline="always", cache=True)
def collide(v, f, d, i, j, g2, dirs, k):
    """Apply the collision to an accepted pair (i, j) with |g|^2 = g2, direction k of ``dirs``; returns (g.sigma)^2.

    3D: (g.sigma) sigma = (g - |g| n)/2 with n uniform on the sphere; 2D: theta the angle between
    g and sigma (:func:`fill_directions`).
    """
    gx = v[i, 0] - v[j, 0]
    gy = v[i, 1] - v[j, 1]
    if d == 3:
        gz = v[i, 2] - v[j, 2]
        gn = math.sqrt(g2)
        hx = 0.5 * (gx - gn * dirs[0, k])
        hy = 0.5 * (gy - gn * dirs[1, k])
        hz = 0.5 * (gz - gn * dirs[2, k])
        v[i, 0] -= f * hx
        v[i, 1] -= f * hy
        v[i, 2] -= f * hz
        v[j, 0] += f * hx
        v[j, 1] += f * hy
        v[j, 2] += f * hz
        return hx * hx + hy * hy + hz * hz
    cc = dirs[0, k]
    cs = dirs[1, k]
    hx = cc * gx - cs * gy
    hy = cc * gy + cs * gx
    v[i, 0] -= f * hx
    v[i, 1] -= f * hy
    v[j, 0] += f * hx
    v[j, 1] += f * hy
    return cc * g2


@njit(inline="always", cache=True)
def speed2(v, p, d):
    s2 = 0.0
    for k in range(d):
        s2 += v[p, k] * v[p, k]
    return s2


@njit(cache=True)
def _hcs_chunk(v, st, alpha, n_coll, m12, energy, acc, dirs, dpos):
    """Run until ``n_coll`` collisions; acc[0] += candidates, acc[1] += g_max (g.s)^2 / v0^3.

    ``dirs``, ``dpos[0]``: the replica's direction buffer and the next unused entry in it.
    """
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
    kd = dpos[0]
    nb = dirs.shape[1]
    # the random state lives in registers during the rejection loop
    s0 = st[0]
    s1 = st[1]
    s2 = st[2]
    s3 = st[3]
    nu = np.uint64(n)
    nu1 = np.uint64(n - 1)
    while done < n_coll:
        i, j, u, s0, s1, s2, s3 = draw_pair(s0, s1, s2, s3, nu, nu1)
        u *= gmax
        ncand += 1.0
        g2 = pair_g2(v, d, i, j)
        if u * u >= g2:
            continue
        if kd == nb:
            s0, s1, s2, s3 = fill_directions(dirs, d, s0, s1, s2, s3)
            kd = 0
        gs2 = collide(v, f, d, i, j, g2, dirs, kd)
        kd += 1
        done += 1
        x0 = 4.0 * e / (d * n)
        loss += gmax * gs2 / (x0 * math.sqrt(x0))
        e -= el * gs2
        a = speed2(v, i, d)
        b = speed2(v, j, d)
        if a > q2 or b > q2:
            q1, q2 = push(a, q1, q2)
            q1, q2 = push(b, q1, q2)
            gmax = math.sqrt(q1) + math.sqrt(q2)
    st[0] = s0
    st[1] = s1
    st[2] = s2
    st[3] = s3
    dpos[0] = kd
    m12[0] = math.sqrt(q1)
    m12[1] = math.sqrt(q2)
    energy[0] = e
    acc[0] += ncand
    acc[1] += loss


@njit(inline="always", cache=True)
def _squares_into(w, c2, n, d):
    """c2[p] = |v_p|^2 from the flat velocities ``w`` (one vectorised pass, no reduction)."""
    if d == 3:
        for p in range(n):
            c2[p] = w[3 * p] * w[3 * p] + w[3 * p + 1] * w[3 * p + 1] + w[3 * p + 2] * w[3 * p + 2]
    else:
        for p in range(n):
            c2[p] = w[2 * p] * w[2 * p] + w[2 * p + 1] * w[2 * p + 1]


@njit(inline="always", cache=True)
def _squares_sum(w, c2, n, d):
    """c2[p] = |v_p|^2 from the flat velocities ``w``; returns sum c2, in a fixed order (as :func:`_momentum`)."""
    m = n - n % 4
    a0 = a1 = a2 = a3 = 0.0
    for p in range(0, m, 4):
        q = d * p
        if d == 3:     # loop-invariant: the compiler unswitches it
            x0 = w[q] * w[q] + w[q + 1] * w[q + 1] + w[q + 2] * w[q + 2]
            x1 = w[q + 3] * w[q + 3] + w[q + 4] * w[q + 4] + w[q + 5] * w[q + 5]
            x2 = w[q + 6] * w[q + 6] + w[q + 7] * w[q + 7] + w[q + 8] * w[q + 8]
            x3 = w[q + 9] * w[q + 9] + w[q + 10] * w[q + 10] + w[q + 11] * w[q + 11]
        else:
            x0 = w[q] * w[q] + w[q + 1] * w[q + 1]
            x1 = w[q + 2] * w[q + 2] + w[q + 3] * w[q + 3]
            x2 = w[q + 4] * w[q + 4] + w[q + 5] * w[q + 5]
            x3 = w[q + 6] * w[q + 6] + w[q + 7] * w[q + 7]
        c2[p] = x0
        c2[p + 1] = x1
        c2[p + 2] = x2
        c2[p + 3] = x3
        a0 += x0
        a1 += x1
        a2 += x2
        a3 += x3
    t1 = (a0 + a1) + (a2 + a3)
    for p in range(m, n):
        x = 0.0
        for k in range(d):
            x += w[d * p + k] * w[d * p + k]
        c2[p] = x
        t1 += x
    return t1


@njit(cache=True, fastmath=REDUCE)
def _power_sums_measured(c2):
    """(sum c2, sum c2^2, sum c2^3) by vectorised, reassociated sums: for the HCS loop only, whose
    chain they do not feed (there the energy is a measurement, and the rescaling by a power of two it
    decides leaves the chain unchanged), unlike the Green-Kubo clock (:func:`squares`)."""
    t1 = 0.0
    t2 = 0.0
    t3 = 0.0
    for p in range(c2.shape[0]):
        x = c2[p]
        t1 += x
        t2 += x * x
        t3 += x * x * x
    return t1, t2, t3


@njit(cache=True)
def squares(v, c2):
    """One pass: c2[p] = |v_p|^2; returns sum c2 (twice the kinetic energy).

    The sum feeds the time step and the rescaling of the chain, so it is taken in a fixed order
    (four partial sums, as :func:`_momentum`), not by a reassociated (fast-math) reduction.
    """
    n, d = v.shape
    return _squares_sum(v.reshape(n * d), c2, n, d)


@njit(cache=True)
def _bits_max(bits):
    """The largest entry of an int64 array (0 if all are negative)."""
    q = np.int64(0)
    for p in range(bits.shape[0]):
        x = bits[p]
        q = x if x > q else q
    return q


@njit(cache=True)
def _bits_below(bits, q1):
    """The largest entry below ``q1`` (0 if none) and the number of entries equal to ``q1``."""
    q = np.int64(0)
    k = 0
    for p in range(bits.shape[0]):
        x = bits[p]
        y = x if x < q1 else np.int64(0)
        q = y if y > q else q
        k += 1 if x == q1 else 0
    return q, k


@njit(cache=True)
def top2(c2):
    """The two largest entries (q1 >= q2) of c2 >= 0 (q2 = q1 if q1 is repeated): exact whatever the order.

    Two passes over the bit patterns of the entries read as int64 (for non-negative doubles that
    order is the order of the values, so the result is the same number bit for bit): the maximum,
    then the maximum of the entries below it and the number of entries equal to it.  Integer
    maximum reductions vectorise, floating-point ones do not here (0.1-0.2 instead of 1.1-1.3 ns per
    particle for one branchy pass, ``benchmarks/bench_dsmc_parts.py``).
    """
    bits = c2.view(np.int64)
    q1 = _bits_max(bits)
    q2, k = _bits_below(bits, q1)
    if k > 1:
        q2 = q1
    return np.int64(q1).view(np.float64), np.int64(q2).view(np.float64)


@njit(cache=True)
def pow2_rescale(v, c2, t1):
    """Multiply v (and c2 = |v|^2) by the power of two that brings v0^2 = 2 t1/(dN) back into [1/2, 2].

    ``t1`` is the sum of c2. Scaling by 2^k is exact in floating point, so the chain does not change;
    returns 2^k (1.0 when v0^2 was already in range and nothing was done).
    """
    n, d = v.shape
    x0 = 2.0 * t1 / (d * n)
    if 0.5 <= x0 <= 2.0:
        return 1.0
    lam = math.ldexp(1.0, -int(round(0.5 * math.log2(x0))))
    w = v.reshape(n * d)
    for p in range(n * d):
        w[p] *= lam
    for p in range(n):
        c2[p] *= lam * lam
    return lam


#: Samples of the HCS run between two zeroings of the momentum (see :func:`_refresh`).
_CENTER_EVERY = 4


@njit(cache=True)
def _refresh(v, c2, m12, energy, zero_momentum):
    r"""Exact energy and speed bounds from the velocities, rescaled by a power of two if needed.

    Sets ``energy[0]`` = :math:`E = \sum_p v_p^2/2` and ``m12`` = the two largest speeds (exact), and
    multiplies the stored velocities by :math:`2^k` (exact in floating point, so the chain does not
    change) when :math:`v_0^2 = 4E/(dN)` has left [1/2, 2] (the cooling gas would otherwise drift
    towards underflow).  With ``zero_momentum`` (every ``_CENTER_EVERY`` samples: the drift that
    rounding adds is far below the thermal speed in between, and a fixed schedule keeps the chain
    independent of any rounding) the momentum is set to zero first (:func:`center`, fused with the
    squares).  Returns (:math:`\sum c^4`, :math:`\sum c^6`) over the particles in units of the
    current :math:`v_0`, and leaves :math:`|v_p|^2` in ``c2``.
    """
    n, d = v.shape
    w = v.reshape(n * d)
    if zero_momentum:
        # the passes of center and squares fused (the same numbers)
        mx, my, mz = _momentum(w, n, d)
        if d == 3:
            for p in range(n):
                a = w[3 * p] - mx
                b = w[3 * p + 1] - my
                c = w[3 * p + 2] - mz
                w[3 * p] = a
                w[3 * p + 1] = b
                w[3 * p + 2] = c
                c2[p] = a * a + b * b + c * c
        else:
            for p in range(n):
                a = w[2 * p] - mx
                b = w[2 * p + 1] - my
                w[2 * p] = a
                w[2 * p + 1] = b
                c2[p] = a * a + b * b
    else:
        _squares_into(w, c2, n, d)
    t1, t2, t3 = _power_sums_measured(c2)
    lam2 = pow2_rescale(v, c2, t1) ** 2
    t1 *= lam2
    t2 *= lam2 * lam2
    t3 *= lam2 * lam2 * lam2
    x0 = 2.0 * t1 / (d * n)
    q1, q2 = top2(c2)
    m12[0] = math.sqrt(q1)
    m12[1] = math.sqrt(q2)
    energy[0] = 0.5 * t1
    return t2 / (x0 * x0), t3 / (x0 * x0 * x0)


@njit(cache=True, fastmath=REDUCE)
def _pair_g3(v, x0):
    """Mean of |c_a - c_b|^3 over the two fixed pairings (p, p + N/2) and (2p, 2p + 1), p < N/2."""
    n, d = v.shape
    w = v.reshape(n * d)
    half = n // 2
    h = half * d
    g3 = 0.0
    if d == 3:
        for p in range(half):
            x = w[3 * p] - w[3 * p + h]
            y = w[3 * p + 1] - w[3 * p + 1 + h]
            z = w[3 * p + 2] - w[3 * p + 2 + h]
            gg = x * x + y * y + z * z
            x = w[6 * p] - w[6 * p + 3]
            y = w[6 * p + 1] - w[6 * p + 4]
            z = w[6 * p + 2] - w[6 * p + 5]
            hh = x * x + y * y + z * z
            g3 += gg * math.sqrt(gg) + hh * math.sqrt(hh)
    else:
        for p in range(half):
            x = w[2 * p] - w[2 * p + h]
            y = w[2 * p + 1] - w[2 * p + 1 + h]
            gg = x * x + y * y
            x = w[4 * p] - w[4 * p + 2]
            y = w[4 * p + 1] - w[4 * p + 3]
            hh = x * x + y * y
            g3 += gg * math.sqrt(gg) + hh * math.sqrt(hh)
    return g3 / (half * x0 * math.sqrt(x0))


@njit(cache=True, fastmath=REDUCE)
def _speed_histogram(c2, x0, dc, hist, idx, counts):
    """hist[b] += number of particles with speed c = |v|/v0 in [b dc, (b + 1) dc).

    Scratch: ``idx`` (N,) int32, ``counts`` (4, bins + 1) int64.  A vectorised pass computes the
    bins (speeds beyond the last bin go to bin ``bins``, not counted), then four interleaved
    integer counts (particles p mod 4) keep the increments of one bin from waiting on each other.
    """
    n = c2.shape[0]
    nb = hist.shape[0]
    scale = 1.0 / (x0 * dc * dc)
    top = float(nb)
    for p in range(n):
        idx[p] = np.int32(min(math.sqrt(c2[p] * scale), top))
    counts[:] = 0
    m = n - n % 4
    for p in range(0, m, 4):
        counts[0, idx[p]] += 1
        counts[1, idx[p + 1]] += 1
        counts[2, idx[p + 2]] += 1
        counts[3, idx[p + 3]] += 1
    for p in range(m, n):
        counts[0, idx[p]] += 1
    for k in range(nb):
        hist[k] += (counts[0, k] + counts[1, k]) + (counts[2, k] + counts[3, k])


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
    idx = np.empty(n, np.int32)
    counts = np.empty((4, hist.shape[0] + 1), np.int64)
    m12 = np.zeros(2)
    energy = np.zeros(1)
    acc = np.zeros(2)
    dirs = np.empty((3, NDIR))
    dpos = np.full(1, NDIR)      # empty: filled at the first collision
    m12[0], m12[1] = renormalise(v, c2)
    energy[0] = 0.25 * d * n
    left = burn_coll
    nref = 0
    while left > 0:
        k = min(chunk, left)
        _hcs_chunk(v, st, alpha, k, m12, energy, acc, dirs, dpos)
        left -= k
        out[7] += k
        nref += 1
        _refresh(v, c2, m12, energy, nref % _CENTER_EVERY == 0)
    acc[0] = 0.0
    acc[1] = 0.0
    left = meas_coll
    while left > 0:
        k = min(chunk, left)
        _hcs_chunk(v, st, alpha, k, m12, energy, acc, dirs, dpos)
        left -= k
        out[6] += k
        # the schedule counts the samples of the whole run (out[0] accumulates over calls)
        s4, s6 = _refresh(v, c2, m12, energy, (int(out[0]) + 1) % _CENTER_EVERY == 0)
        x0 = 4.0 * energy[0] / (d * n)
        _speed_histogram(c2, x0, dc, hist, idx, counts)
        out[0] += 1.0
        out[1] += s4 / n
        out[2] += s6 / n
        out[3] += _pair_g3(v, x0)
    out[4] += acc[0]
    out[5] += acc[1]
    renormalise(v, c2)


@njit(parallel=True, cache=True)
def hcs_replicas(v, st, alpha, burn_coll, meas_coll, chunk, dc, out, hist):
    """All replicas in parallel (``prange``): v (R, N, d), st (R, 4), out (R, 8), hist (R, bins).

    ``burn_coll``, ``meas_coll`` and ``chunk`` are numbers of collisions per replica (not per
    particle); see :func:`_hcs_replica` for the accumulators.
    """
    for r in prange(v.shape[0]):
        _hcs_replica(v[r], st[r], alpha, burn_coll, meas_coll, chunk, dc, out[r], hist[r])
