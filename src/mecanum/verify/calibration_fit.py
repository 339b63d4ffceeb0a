"""Weighted least squares with covariance, and what a run cannot identify (calibration).

The two-pass (feasible generalised) least-squares fit of ``docs/theory/calibration.md``
(C3), its sandwich covariance (C4), and the identifiability tools of (C5): the null
space of the scaled Jacobian, the noise-corrected screening σ, the parameter groups the
null space links, and the pose noise of a ground-truth series.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["EXCITATION_LIMIT", "pose_noise"]


#: A parameter whose 1-σ uncertainty exceeds this fraction of its natural size (the
#: nominal radius or lever arm; 1 for η and the lever scale; 1 rad for a roller angle)
#: is not excited by the run: it is held at its nominal value, with a warning. 5 % is
#: coarser than any useful calibration (radius errors of practical interest are 1–5 %).
EXCITATION_LIMIT = 0.05


#: Singular values of the scaled Jacobian below this fraction of the largest are exact
#: null directions (parameters that only enter in combination, or not at all): algebraic
#: combinations give 1e-15, the weakest real excitation in a noisy run ~1e-3.
RANK_RTOL = 1e-8


#: Screening: a direction is informative only if its information exceeds the noise's own
#: by this many standard deviations of the noise part (which scatters by √(2/K)).
NOISE_MARGIN = 4.0


#: A null-space projector entry above this links two parameters into a combination.
_LINK = 1e-6


@dataclass(frozen=True, slots=True)
class _Fit:
    x: np.ndarray
    cov: np.ndarray
    s2: float
    rms_raw: np.ndarray
    m: int
    singular_values: np.ndarray


def _whitener(S: np.ndarray) -> np.ndarray:
    """L⁻¹ with L Lᵀ = S, a residual covariance (floored so that it stays invertible)."""
    floor = max(np.trace(S) / S.shape[0], 1e-300) * 1e-10
    L = np.linalg.cholesky(S + floor * np.eye(S.shape[0]))
    return np.linalg.inv(L)


def _psd_part(S: np.ndarray) -> np.ndarray:
    w, v = np.linalg.eigh(0.5 * (S + S.T))
    return (v * np.clip(w, 0.0, None)) @ v.T


def _weighted_fit(
    rows_of,
    x0: np.ndarray,
    scale: np.ndarray,
    basis: np.ndarray,
    noise_of=None,
    encoder_cov: np.ndarray | None = None,
) -> _Fit:
    """Minimise Σ_k r_kᵀ Σ_r⁻¹ r_k, x = x0 + scale ⊙ (basis z); two passes (FGLS).

    Pass 1 is unweighted. Its residuals estimate the per-window covariance; with
    ``noise_of`` (x ↦ J(x) Σ_D J(x)ᵀ, the part the ground truth's noise contributes
    through the model) that part follows the parameters in pass 2 and the rest S₀ is held:
    Σ_r(x) = S₀ + J(x) Σ_D J(x)ᵀ. Minimising with this weight is the maximum-likelihood
    estimate of the errors-in-variables problem (docs/theory/calibration.md (C3)); with a
    fixed weight the noisy regressor D would bias the radii up.

    With ``encoder_cov`` (the encoders' own noise per window, 2 q²/12 I from their
    quantisation) the weight is the noise *model* S_q + J(x) Σ_D J(x)ᵀ instead of S₀
    estimated from the residuals (a few tens of windows cannot estimate an n × n weight:
    the residuals then fit it, and σ come out too small), and the covariance is the
    leverage-corrected (CR3) sandwich: right whether or not the model's weight is the
    true one (docs/theory/verification-logs.md (L4)).
    """
    from scipy.optimize import least_squares

    r = basis.shape[1]

    def x_of(z):
        return x0 + scale * (basis @ z)

    def run(weight_of, z0):
        def fun(z):
            x = x_of(z)
            return (rows_of(x) @ weight_of(x).T).ravel()

        return least_squares(
            fun,
            z0,
            method="lm",
            jac="3-point",
            xtol=1e-15,
            ftol=1e-15,
            gtol=1e-15,
            max_nfev=200 * (r + 1),
        )

    n_cols = rows_of(x0).shape[1]
    eye = np.eye(n_cols)
    first = run(lambda x: eye, np.zeros(r))
    x1 = x_of(first.x)
    rows = rows_of(x1)
    k = rows.shape[0]
    S = rows.T @ rows / max(k - r / n_cols, 1.0)
    if encoder_cov is not None and noise_of is not None:

        def weight_of(x):
            return _whitener(encoder_cov + noise_of(x))

        second = run(weight_of, first.x)
        m = second.fun.size
        Jz = second.jac
        s2 = float(second.fun @ second.fun) / max(m - r, 1)
        # The sandwich with each window's score corrected for its leverage (the
        # cluster-robust CR3, a jackknife): with a few tens of windows the plain sandwich
        # is too small by the windows' own pull on the fit (docs/theory/verification-logs.md).
        bread = np.linalg.pinv(Jz.T @ Jz)
        Jw = Jz.reshape(k, n_cols, r)
        rw = second.fun.reshape(k, n_cols)
        H = np.einsum("kir,rs,kjs->kij", Jw, bread, Jw)
        adj = np.linalg.solve(np.eye(n_cols) - H, rw[:, :, None])[:, :, 0]
        g = np.einsum("kir,ki->kr", Jw, adj)
        cov_z = bread @ (g.T @ g) @ bread
        cov = (basis @ cov_z @ basis.T) * np.outer(scale, scale)
        rows = rows_of(x_of(second.x))
        return _Fit(
            x=x_of(second.x),
            cov=cov,
            s2=s2,
            rms_raw=np.sqrt(np.mean(rows**2, axis=0)),
            m=m,
            singular_values=np.linalg.svd(Jz, compute_uv=False),
        )
    if noise_of is None:
        W = _whitener(S)

        def weight_of(x):
            return W
    else:
        S0 = _psd_part(S - noise_of(x1))

        def weight_of(x):
            return _whitener(S0 + noise_of(x))

    second = run(weight_of, first.x)
    m = second.fun.size
    Jz = second.jac
    s2 = float(second.fun @ second.fun) / max(m - r, 1)
    sv = np.linalg.svd(Jz, compute_uv=False)
    # Covariance: the sandwich (JᵀJ)⁻¹ (Σ_k g_k g_kᵀ) (JᵀJ)⁻¹ with g_k = J_kᵀ r_k summed
    # over window k. It equals s² (JᵀJ)⁻¹ when the estimated weight is the true residual
    # covariance, and stays right when it is not (the weight is itself estimated from
    # the residuals; docs/theory/calibration.md (C4)).
    bread = np.linalg.pinv(Jz.T @ Jz)
    g = (Jz * second.fun[:, None]).reshape(k, n_cols, r).sum(axis=1)
    cov_z = bread @ (g.T @ g) @ bread * k / max(k - r, 1)
    cov_u = basis @ cov_z @ basis.T
    cov = cov_u * np.outer(scale, scale)
    rows = rows_of(x_of(second.x))
    return _Fit(
        x=x_of(second.x),
        cov=cov,
        s2=s2,
        rms_raw=np.sqrt(np.mean(rows**2, axis=0)),
        m=m,
        singular_values=sv,
    )


def _scaled_jacobian(rows_of, x0: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """d r / d u at x0 with x = x0 + scale ⊙ u, shape (K, n, p) (central differences)."""
    eps = 1e-6
    cols = []
    for j in range(x0.size):
        xp, xm = x0.copy(), x0.copy()
        xp[j] += eps * scale[j]
        xm[j] -= eps * scale[j]
        cols.append((rows_of(xp) - rows_of(xm)) / (2 * eps))
    return np.stack(cols, axis=-1)


def _null_space(A: np.ndarray) -> np.ndarray:
    """Orthonormal null directions (columns) of the scaled Jacobian A (K, n, p)."""
    A = A.reshape(-1, A.shape[-1])
    _, s, vt = np.linalg.svd(A, full_matrices=True)
    smax = s[0] if s.size and s[0] > 0 else 1.0
    rank = int(np.sum(s > RANK_RTOL * smax))
    return vt[rank:].T


def pose_noise(pose) -> tuple[float, float]:
    """σ of white noise on a ground-truth pose series: (position [m], heading [rad]).

    From fourth differences, which remove smooth motion (a fourth difference of the motion
    is x⁗ Δt⁴, negligible at log rates; second differences would still see the
    centripetal acceleration of a fast turn): for white noise of σ, Δ⁴p has σ √70. The
    median absolute deviation (× 1.4826) ignores the few samples where the motion itself
    changes abruptly.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> t = np.linspace(0, 10, 2001)
    >>> pose = np.stack([0.1 * t, np.sin(t), 0 * t], 1) + rng.normal(0, 1e-3, (2001, 3))
    >>> [round(v, 4) for v in pose_noise(pose)]
    [0.001, 0.001]
    """
    p = np.asarray(pose, dtype=float)
    if p.shape[0] < 9:
        return 0.0, 0.0
    d4 = np.diff(p, n=4, axis=0)
    mad = 1.4826 * np.median(np.abs(d4 - np.median(d4, axis=0)), axis=0) / math.sqrt(70)
    return float(math.sqrt(0.5 * (mad[0] ** 2 + mad[1] ** 2))), float(mad[2])


def _linear_sigma(rows_of, x0, A, basis, G, cov_D) -> np.ndarray:
    """σ of u (scaled parameters) of the Gauss–Newton step from x0: the screening.

    The information AᵀA is corrected for the ground truth's noise: a regressor that is
    pure noise (the lateral displacement of a forward-only run) has a non-zero column,
    and without the correction the fit would "explain" the ground-truth noise with it
    (errors in variables). E[noise part of AᵀA]_jl = K tr(G_jᵀ WᵀW G_l Σ_D).
    """
    r0 = rows_of(x0)
    K, n, _ = A.shape
    Az = A @ basis  # (K, n, r)
    z, *_ = np.linalg.lstsq(Az.reshape(K * n, -1), -r0.ravel(), rcond=None)
    r1 = r0 + Az @ z
    W = _whitener(r1.T @ r1 / max(K - basis.shape[1] / n, 1.0))
    Aw = np.einsum("ij,kjr->kir", W, A).reshape(K * n, -1)
    rw = (r1 @ W.T).ravel()
    s2 = float(rw @ rw) / max(rw.size - basis.shape[1], 1)
    WG = np.einsum("ij,pjk->pik", W, G)  # (p, n, 3)
    noise = K * np.einsum("pik,kl,qil->pq", WG, cov_D, WG)
    raw = Aw.T @ Aw
    # A parameter whose sensitivity is not clearly above what the noise alone gives (its
    # ratio raw / noise below 1 + NOISE_MARGIN·√(2/K): the noise part itself scatters by
    # √(2/K)) is not excited: its column is the ground truth's noise.
    with np.errstate(over="ignore"):
        snr = np.diag(raw) / np.maximum(np.diag(noise), 1e-300)
    flat = (snr < 1.0 + NOISE_MARGIN * math.sqrt(2.0 / K)) & (np.diag(noise) > 0)
    if flat.any():
        return np.where(flat, 1e300 / np.maximum(snr, 1e-300), 0.0)
    info = basis.T @ (raw - noise) @ basis
    w, v = np.linalg.eigh(0.5 * (info + info.T))
    good = w > max(w.max(), 1e-300) * 1e-12
    out = np.sqrt(
        np.clip(np.diag(basis @ (s2 * (v[:, good] / w[good]) @ v[:, good].T) @ basis.T), 0, None)
    )
    if good.all():
        return out
    # A direction with no information beyond the noise: infinite σ along it; the
    # parameter that carries most of it is the one to hold first.
    weight = np.abs(basis @ v[:, ~good]).max(axis=1)
    return np.where(weight > 0.5 * weight.max(), 1e300 * weight, out)


def _groups(null: np.ndarray, names: list[str]) -> list[list[int]]:
    """Parameters linked by the null space, as connected groups of indices."""
    if null.size == 0:
        return []
    P = null @ null.T
    p = len(names)
    seen: set[int] = set()
    out = []
    for j in range(p):
        if j in seen or P[j, j] <= _LINK:
            continue
        group, stack = [], [j]
        while stack:
            k = stack.pop()
            if k in seen:
                continue
            seen.add(k)
            group.append(k)
            stack += [m for m in range(p) if m not in seen and abs(P[k, m]) > _LINK]
        out.append(sorted(group))
    return out


def _describe_combination(names, idx, null, scale) -> str:
    """The undetermined change of a combination group, in the parameters' own units."""
    v = np.linalg.svd(null[idx], full_matrices=False)[0][:, 0] * scale[idx]
    v = v / v[np.argmax(np.abs(v))]
    terms = " ".join(
        f"{'+' if c >= 0 else '−'} {abs(c):.3g}·{names[i]}"
        for c, i in zip(v, idx, strict=True)
        if abs(c) > 1e-6
    )
    return terms.lstrip("+ ")
