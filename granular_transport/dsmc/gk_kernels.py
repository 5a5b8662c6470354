r"""Compiled (numba) Green-Kubo run of the DSMC cooling state: flux totals, correlations, the loop.

The collision chain is the one of :mod:`granular_transport.dsmc.kernels` (its building blocks are
imported from there); this module adds what the Green-Kubo measurement of
:func:`granular_transport.dsmc.green_kubo.transport` needs (``docs/dsmc.md`` 6):

- the totals over the particles of the flux basis functions, kept up to date collision by
  collision: per collision the old and new velocities of the pair are logged, and the log is
  folded into the totals in vectorised batches before every use (:func:`_fold`); they are
  recomputed from scratch (:func:`_recompute`) whenever the velocities are rescaled, since
  rescaling them would also rescale the rounding errors of the hotter past;
- the correlations of the sampled totals over the lags of each sector (:func:`_lag_products`);
- the one-particle moments at every refresh (:func:`_moments`).

The loop itself (:func:`_gk_replica`) is compiled without fast-math flags, like the chain's
building blocks, so that its chain (and its time step, from the tracked energy) is the same bit for
bit however it was compiled (see :mod:`granular_transport.dsmc.kernels`); the fold of the totals
and the moments are measurements.

Importing this module imports numba; :mod:`granular_transport.dsmc.green_kubo` imports it only
inside :func:`~granular_transport.dsmc.green_kubo.transport`.
"""
import math

import numpy as np
from numba import njit, prange

from granular_transport.dsmc.kernels import (NDIR, REDUCE, center, collide, draw_pair, fill_directions,
                                             pair_g2, pow2_rescale, push, renormalise, squares, top2)

__all__ = ["gk_replicas"]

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
    w = v.reshape(n * d)
    for k in range(d):
        for p in range(n):
            soa[k, p] = w[d * p + k]
    for c in range(tot.shape[0]):
        tot[c] = 0.0
    _fold(tot, K, d, soa[0], soa[1], soa[2], n, 1.0)


#: Logged velocities (per list: new / old) after which the log is folded into the totals.
_LOG = 1024


@njit(inline="always", cache=True, fastmath=REDUCE)
def _basis_sums(m, d, bx, by, bz, nb):
    """Sums over the velocities (bx, by, bz)[:nb] of c_a c_b x^m and c_a x^(m+1), x = c^2, for one m <= 3.

    Returns the nine sums: (xx, yy, zz, xy, xz, yz) times x^m, then (x, y, z) times x^(m+1) (the z
    terms 0 in 2D).  Inlined with constant ``m`` and ``d`` (see :func:`_fold`): one pass over the
    velocities per m keeps the accumulators few (one pass for all m, with up to 36 of them, took
    4.6 instead of 3.3 ns per velocity at K = 3, d = 3), and the compiler vectorises the loop.
    """
    a0 = a1 = a2 = a3 = a4 = a5 = 0.0
    u0 = u1 = u2 = 0.0
    for k in range(nb):
        ax = bx[k]
        ay = by[k]
        xx = ax * ax
        yy = ay * ay
        xy = ax * ay
        az = 0.0
        zz = 0.0
        xz = 0.0
        yz = 0.0
        if d == 3:
            az = bz[k]
            zz = az * az
            xz = ax * az
            yz = ay * az
        x = xx + yy + zz
        w = 1.0
        if m == 1:
            w = x
        elif m == 2:
            w = x * x
        elif m == 3:
            w = x * x * x
        a0 += w * xx
        a1 += w * yy
        a2 += w * zz
        a3 += w * xy
        a4 += w * xz
        a5 += w * yz
        wx = w * x
        u0 += wx * ax
        u1 += wx * ay
        u2 += wx * az
    return (a0, a1, a2, a3, a4, a5, u0, u1, u2)


@njit(inline="always", cache=True, fastmath=REDUCE)
def _basis_sums_at(m, d, bx, by, bz, nb):
    """:func:`_basis_sums` for a run-time m in 0..3, each branch inlined with m constant (d is constant here)."""
    if m == 0:
        return _basis_sums(0, d, bx, by, bz, nb)
    if m == 1:
        return _basis_sums(1, d, bx, by, bz, nb)
    if m == 2:
        return _basis_sums(2, d, bx, by, bz, nb)
    return _basis_sums(3, d, bx, by, bz, nb)


@njit(cache=True, fastmath=REDUCE)
def _fold(tot, K, d, bx, by, bz, nb, sign):
    """tot += sign * (sum over the logged velocities (bx, by, bz)[:nb] of every basis column).

    The velocities of the particles that collided are logged (old ones in one list, new ones in
    the other) and folded into the totals in batches: the same sums as updating collision by
    collision, in vectorised loops over contiguous velocities, one per power m of c^2
    (:func:`_basis_sums`, here with constant m and d).  The traceless tensor
    D_ab = c_a c_b - delta_ab c^2/d is formed from the sums of c_a c_b (linear: the trace is
    subtracted once per batch, not per velocity).
    """
    nt = 3 if d == 2 else 6
    for m in range(K):
        if d == 3:
            r = _basis_sums_at(m, 3, bx, by, bz, nb)
        else:
            r = _basis_sums_at(m, 2, bx, by, bz, nb)
        c = nt * m
        if d == 3:
            tr = (r[0] + r[1] + r[2]) * (1.0 / 3.0)
            tot[c] += sign * (r[0] - tr)
            tot[c + 1] += sign * (r[1] - tr)
            tot[c + 2] += sign * (r[2] - tr)
            tot[c + 3] += sign * r[3]
            tot[c + 4] += sign * r[4]
            tot[c + 5] += sign * r[5]
        else:
            tr = 0.5 * (r[0] + r[1])
            tot[c] += sign * (r[0] - tr)
            tot[c + 1] += sign * (r[1] - tr)
            tot[c + 2] += sign * r[3]
        c = K * nt + m * d
        for k in range(d):
            tot[c + k] += sign * r[6 + k]


@njit(cache=True)
def _fold_log(tot, K, d, lognew, logold, nlog):
    """Fold both logs (new velocities +, old ones -) into the totals; returns 0 (the new log length)."""
    if nlog > 0:
        _fold(tot, K, d, lognew[0], lognew[1], lognew[2], nlog, 1.0)
        _fold(tot, K, d, logold[0], logold[1], logold[2], nlog, -1.0)
    return 0


@njit(cache=True, fastmath=REDUCE)
def _moments(c2, x0, out):
    """out[m] += <(c^2/x0)^(m+1)> over the particles, m = 0 .. len(out) - 1 <= 8.

    A measurement (the chain does not use it): one vectorised pass with nine reassociated running
    sums (the unused ones dropped), the powers of x = c^2/x0 formed from x, x^2, x^3, x^4.
    """
    n = c2.shape[0]
    inv = 1.0 / x0
    a1 = a2 = a3 = a4 = a5 = a6 = a7 = a8 = a9 = 0.0
    for p in range(n):
        x = c2[p] * inv
        x2 = x * x
        x3 = x2 * x
        x4 = x2 * x2
        a1 += x
        a2 += x2
        a3 += x3
        a4 += x4
        a5 += x4 * x
        a6 += x3 * x3
        a7 += x4 * x3
        a8 += x4 * x4
        a9 += x4 * x4 * x
    sums = (a1, a2, a3, a4, a5, a6, a7, a8, a9)
    for m in range(out.shape[0]):
        out[m] += sums[m] / n


#: Refreshes of the bounds between two full renormalisations (zero momentum, totals recomputed) at
#: the latest.
_FULL_EVERY = 16


@njit(inline="always", cache=True)
def _block_products(pk, ring, a, q, u, top, block):
    """pk[s] += sum_c a[q + c] * ring[q + c, u + s] for s < top, c < ``block`` (2, 3 or 6; a constant here).

    The rows of the block are summed in registers and pk is loaded and stored once per lag (one
    vectorised loop over s), in the order ((q, q+1) + (q+2, q+3)) + (q+4, q+5) for 6 rows,
    (q, q+1) + q+2 for 3.
    """
    x0 = ring[q, u:u + top]
    x1 = ring[q + 1, u:u + top]
    a0 = a[q]
    a1 = a[q + 1]
    if block == 2:
        for s in range(top):
            pk[s] += a0 * x0[s] + a1 * x1[s]
        return
    x2 = ring[q + 2, u:u + top]
    a2 = a[q + 2]
    if block == 3:
        for s in range(top):
            pk[s] += (a0 * x0[s] + a1 * x1[s]) + a2 * x2[s]
        return
    x3 = ring[q + 3, u:u + top]
    x4 = ring[q + 4, u:u + top]
    x5 = ring[q + 5, u:u + top]
    a3 = a[q + 3]
    a4 = a[q + 4]
    a5 = a[q + 5]
    for s in range(top):
        pk[s] += ((a0 * x0[s] + a1 * x1[s]) + (a2 * x2[s] + a3 * x3[s])) + (a4 * x4[s] + a5 * x5[s])


@njit(cache=True)
def _lag_products(prod, ring, a, block, u, top):
    """prod[k, s] += sum_c a[q] * ring[q, u + s], q = k block + c, c < block, s < top (column u + s of ring: the sample s steps back).

    One sector (tensor or vector; ``block`` = its number of components, 2, 3 or 6): the block's rows
    are combined per lag (:func:`_block_products`), so each output row is read and written once
    while ``ring`` is streamed once.  Each sector has its own ring, as long as its own longest lag,
    so the tensor ring does not carry the vector sector's longer lags.
    """
    for k in range(a.shape[0] // block):
        pk = prod[k, :top]
        if block == 6:
            _block_products(pk, ring, a, 6 * k, u, top, 6)
        elif block == 3:
            _block_products(pk, ring, a, 3 * k, u, top, 3)
        else:
            _block_products(pk, ring, a, 2 * k, u, top, 2)


@njit(cache=True)
def _gk_replica(v, st, alpha, K, burn_tau, run_tau, dt, renorm_tau, cnt, ctens, cvec, mtens, mvec,
                scal, info):
    """One replica of the Green-Kubo run (see :func:`gk_replicas`)."""
    n, d = v.shape
    nt = 3 if d == 2 else 6
    L = cnt.shape[0]          # the longest lag of either sector
    Lt = ctens.shape[1]       # lags of the tensor (eta) correlations
    Lv = cvec.shape[1]        # lags of the vector (kappa, mu) correlations
    ncol = K * nt + K * d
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
    # time-origin variables of the last Lt (tensor) and Lv (vector) samples, each stored twice
    # (columns Lt - 1 - t % Lt and 2 Lt - 1 - t % Lt, the same with Lv) so that the samples
    # 0, 1, .., Lt - 1 steps back are contiguous (see _lag_products); row k nt + c: component c
    # of the tensor basis function k, row k d + c: component c of the vector one
    ring_t = np.zeros((K * nt, 2 * Lt))
    ring_v = np.zeros((K * d, 2 * Lv))
    a_t = np.zeros(K * nt)
    a_v = np.zeros(K * d)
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
    dirs = np.empty((3, NDIR))
    kd = NDIR                    # next unused direction (empty: filled at the first collision)
    m1, m2 = renormalise(v, c2)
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
            i, j, u, s0, s1, s2, s3 = draw_pair(s0, s1, s2, s3, nu, nu1)
            u *= gmax
            ncand += 1.0
            g2 = pair_g2(v, d, i, j)
            if u * u < g2:
                accepted = True
                break
        if accepted:
            if nlog + 2 > _LOG:
                nlog = _fold_log(tot, K, d, lognew, logold, nlog)
            for k in range(d):
                logold[k, nlog] = v[i, k]
                logold[k, nlog + 1] = v[j, k]
            if kd == NDIR:
                s0, s1, s2, s3 = fill_directions(dirs, d, s0, s1, s2, s3)
                kd = 0
            gs2 = collide(v, f, d, i, j, g2, dirs, kd)
            kd += 1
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
                q1, q2 = push(sa, q1, q2)
                q1, q2 = push(sb, q1, q2)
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
            # time-origin variables X_k (tensor, vector) and the weighted observables (tensor m = 0,
            # vector m = 1) against which they are correlated, laid out alike
            ut = Lt - 1 - ns % Lt
            uv = Lv - 1 - ns % Lv
            for k in range(K):
                for c in range(nt):
                    xk = cur[k * nt + c]
                    ring_t[k * nt + c, ut] = xk
                    ring_t[k * nt + c, ut + Lt] = xk
                    a_t[k * nt + c] = wt[c] * cur[c]
                for c in range(d):
                    xk = cur[K * nt + k * d + c]
                    ring_v[k * d + c, uv] = xk
                    ring_v[k * d + c, uv + Lv] = xk
                    a_v[k * d + c] = cur[K * nt + c]
            # correlations <Psi(t) X_k(t - s)> for the lags s that have a time origin, accumulated
            # straight into the outputs
            _lag_products(ctens, ring_t, a_t, nt, ut, min(ns + 1, Lt))
            _lag_products(cvec, ring_v, a_v, d, uv, min(ns + 1, Lv))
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
            # exact energy and speed bounds; when v0^2 has drifted out of [1/2, 2] (and every
            # _FULL_EVERY refreshes) zero the momentum, multiply the velocities by the power of two
            # that brings v0^2 back into [1/2, 2] (exact) and recompute the totals from scratch:
            # rescaling the totals instead would also rescale the rounding errors of the updates
            # made at the larger speeds of the earlier, hotter gas, which grow every cooling cycle
            t1 = squares(v, c2)
            x0 = 2.0 * t1 / (d * n)
            if x0 < 0.5 or x0 > 2.0 or nrefresh % _FULL_EVERY == 0:
                center(v)
                t1 = squares(v, c2)
                lam = pow2_rescale(v, c2, t1)
                t1 *= lam * lam
                x0 = 2.0 * t1 / (d * n)
                _recompute(v, K, tot, soa)
            q1, q2 = top2(c2)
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
    _moments(c2, 2.0 * squares(v, c2) / (d * n), msum)
    nmom += 1
    for m in range(2 * K + 1):
        scal[m] += msum[m] / nmom * ns
    for s in range(L):
        cnt[s] += max(0, ns - s)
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

    Per replica r (first index of every array): ``cnt[r, s]`` number of time origins at lag s
    (s < L, the longer of the two sectors' lag ranges); ``ctens[r, k, s]`` (s < ctens.shape[2]) sum of :math:`\sum_{ab}\Psi_{ab}(t)X^{(k)}_{ab}(t-s\,dt)` with
    :math:`\Psi = \sum_n D(c_n)` and :math:`X^{(k)} = \sum_n D(c_n)c_n^{2k}`; ``cvec[r, k, s]``
    the same for :math:`\Psi = \sum_n c_n^2c_n` and :math:`X^{(k)} = \sum_n c_n c_n^{2(k+1)}`
    (s < cvec.shape[2]; each sector is correlated only up to its own longest lag);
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
    ``renorm_tau`` the energy and the speed bounds are recomputed exactly, and when :math:`v_0^2` has left
    [1/2, 2] (and at least every ``_FULL_EVERY`` refreshes) the momentum is set to zero, the velocities
    are multiplied by the power of two that brings :math:`v_0^2` back into [1/2, 2], and the totals are
    recomputed from scratch.
    """
    for r in prange(v.shape[0]):
        _gk_replica(v[r], st[r], alpha, K, burn_tau, run_tau, dt, renorm_tau, cnt[r], ctens[r], cvec[r],
                    mtens[r], mvec[r], scal[r], info[r])
