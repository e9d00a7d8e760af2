"""Sea states: wave spectra, directional spreading, a seeded realisation and its kinematics.

The first part of the wave model (SPEC §22): what the sea is, not yet what it does to a vehicle.
The spectra are those of Fossen's MSS, ``LIBRARY/environment/waveSpectrum.m`` and
``torsetSpectrum.m`` (github.com/cybergalactic/MSS at 736a3d1), with its parameters:

=====================  ==========================  ===========================================
``kind``               parameters                  S(ω) (m² s)
=====================  ==========================  ===========================================
``bretschneider``      A, B                        A ω⁻⁵ exp(−B ω⁻⁴)
``pierson-moskowitz``  V20 (wind at 20 m, m/s)     A = 8.1·10⁻³ g², B = 0.74 (g / V20)⁴
``ittc-t0``            Hs, T0 (modal period)       A = 487 Hs² / T0⁴, B = 1949 / T0⁴
``ittc-t1``            Hs, T1 (mean period)        A = 173 Hs² / T1⁴, B = 691 / T1⁴
``ittc-tz``            Hs, Tz (zero crossing)      A = 123 Hs² / Tz⁴, B = 495 / Tz⁴
``jonswap-fetch``      V10 (m/s), fetch (m)        α g² ω⁻⁵ exp(−5/4 (ω0/ω)⁴) 3.3^r
``jonswap``            Hs, ω0, γ                   (1 − 0.287 ln γ) α g² ω⁻⁵ exp(−5/4 (ω0/ω)⁴) γ^r
``torsethaugen``       Hs, ω0                      the double-peaked North Sea spectrum
=====================  ==========================  ===========================================

with r = exp(−(ω − ω0)² / (2 σ² ω0²)), σ = 0.07 below ω0 and 0.09 above; for ``jonswap-fetch``
x̃ = g F / V10², ω0 = 2π 3.5 (g / V10) x̃^−0.33, α = 0.076 x̃^−0.22; for ``jonswap``
α = (5/16) Hs² ω0⁴ / g² and γ outside [1, 7] replaced by DNV-RP-C205's
(γ = 5 for 2π / (ω0 √Hs) ≤ 3.6, exp(5.75 − 1.15 k) up to 5, else 1). g = 9.81 m/s² as in MSS.
One difference: at ω ≤ 0 the spectrum is 0 (MSS moves a first frequency of 0 to 10⁻⁴ rad/s).

A realisation (:func:`realise`) is a sum of components as ``waveDirectionalSpectrum.m`` makes
them: one frequency drawn uniformly in each of N intervals of Δω = ω_max / N, with spreading
one direction drawn in each of M intervals of [−π/2, π/2] around the mean heading (and,
unlike MSS, each direction its own frequency in the interval, the spectrum taken at the
interval's first draw) with
M(μ) = (2/π) cos² μ normalised by the trapezoidal rule, amplitudes a = √(2 S M Δω Δμ), and a
phase uniform on [0, 2π) per component; every draw from a seeded generator. Deep water:
k = ω² / g. Elevation and particle kinematics (:func:`elevation`, :func:`kinematics`) are
linear (Airy) waves in NED (z down): θ = k (x cos β + y sin β) − ω t + φ, ζ = Σ a cos θ, and at a
depth z ≥ 0 the horizontal velocity a ω e^{−kz} cos θ along the heading β, the downward velocity
−a ω e^{−kz} sin θ, their time derivatives the particle accelerations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .core import sea as sea_core
from .core.kinematics import rotation
from .core.sea import shape_factors
from .errors import ParameterError

__all__ = [
    "MAX_COMPONENTS",
    "MODELS",
    "SPECTRA",
    "G",
    "SeaState",
    "WaveComponents",
    "WaveLoads",
    "elevation",
    "kinematics",
    "realise",
    "sea_at_hull",
    "spectral_moment",
    "spectrum",
    "spheroid_rao",
]

Array = NDArray[np.float64]

#: Gravity of the spectra (MSS's).
G = 9.81
#: Most components of a realised sea (frequencies × directions with spreading).
MAX_COMPONENTS = 20_000
#: Spectrum kinds and the names of their parameters, in order.
SPECTRA: dict[str, tuple[str, ...]] = {
    "bretschneider": ("A", "B"),
    "pierson-moskowitz": ("V20",),
    "ittc-t0": ("Hs", "T0"),
    "ittc-t1": ("Hs", "T1"),
    "ittc-tz": ("Hs", "Tz"),
    "jonswap-fetch": ("V10", "fetch"),
    "jonswap": ("Hs", "w0", "gamma"),
    "torsethaugen": ("Hs", "w0"),
}


def _ab(w: Array, a: float, b: float) -> Array:
    out = np.zeros_like(w)
    pos = w > 0.0
    out[pos] = a * w[pos] ** -5 * np.exp(-b / w[pos] ** 4)
    return out


def _jonswap_shape(w: Array, alpha: float, w0: float, gamma: float) -> Array:
    out = np.zeros_like(w)
    pos = w > 0.0
    wp = w[pos]
    sigma = np.where(wp < w0, 0.07, 0.09)
    s1 = alpha * G**2 * wp**-5 * np.exp(-1.25 * (w0 / wp) ** 4)
    s2 = gamma ** np.exp(-((wp - w0) ** 2) / (2.0 * (sigma * w0) ** 2))
    out[pos] = s1 * s2
    return out


def dnv_gamma(hs: float, w0: float) -> float:
    """DNV-RP-C205's peak enhancement factor from Hs and ω0 (as ``waveSpectrum.m`` type 7).

    Parameters
    ----------
    hs : float
        Significant wave height (m).
    w0 : float
        Peak frequency (rad/s).

    Returns
    -------
    float
        γ: 5 for k = 2π / (ω0 √Hs) ≤ 3.6, exp(5.75 − 1.15 k) for k ≤ 5, else 1.
    """
    k = 2.0 * math.pi / (w0 * math.sqrt(hs))
    if k <= 3.6:
        return 5.0
    if k <= 5.0:
        return math.exp(5.75 - 1.15 * k)
    return 1.0


def _shape_factors(n: float, m: float) -> tuple[float, float, float]:
    # Torsethaugen's normalisation g0 and the γ-correction exponents f1, f2 for (n, m)
    g_arg = (n - 1.0) / m
    if g_arg < 0:
        g0 = 1.0 / ((1.0 / m) * math.gamma(g_arg) * ((n / m) ** (-g_arg)))
    else:
        g0 = 1.0 / ((1.0 / m) * math.gamma(g_arg) / ((n / m) ** g_arg))
    a1m = 4.1
    b1m = 2.0 * (m**0.28) - 5.3
    c1m = -1.45 * (m**0.1) + 0.96
    a2m = 2.2 / (m**3.3) + 0.57
    b2m = -0.58 * m**0.37 + 0.53
    c2m = -1.04 / (m**1.9) + 0.94
    f1 = a1m / (n - b1m) ** (-c1m) if c1m < 0 else a1m * (n - b1m) ** c1m
    f2 = a2m / n ** (-b2m) + c2m if b2m < 0 else a2m * n**b2m + c2m
    return g0, f1, f2


def _torsethaugen(w: Array, hs: float, w0: float) -> Array:
    # torsetSpectrum.m (Norsk Hydro's code in MSS), its constants and branches
    out = np.zeros_like(w)
    if hs <= 0.0:
        return out
    tp = 2.0 * math.pi / w0
    af, ae, au, a10, a1 = 6.6, 2.0, 25.0, 0.7, 0.5
    kg, kg0, kg1, r = 35.0, 3.5, 1.0, 0.857
    k0, k00, m0, b1 = 0.5, 3.2, 4.0, 2.0
    a20, a2, a3, s0, s1, b2, b3 = 0.6, 0.3, 6.0, 0.08, 3.0, 0.7, 3.0
    sig_a2, sig_b2 = 2.0 * 0.07**2, 2.0 * 0.09**2
    tf = af * hs ** (1.0 / 3.0)
    if tp < tf:
        # predominant wind sea
        tl = ae * hs**0.5
        eps1 = (tf - tp) / (tf - tl)
        rpw = (1.0 - a10) * math.exp(-((eps1 / a1) ** 2)) + a10
        hsw = rpw * hs
        hss = math.sqrt(1.0 - rpw**2) * hs
        tpw, tps = tp, tf + b1
        sp = (2.0 * math.pi / 9.81) * hsw / tp**2
        gammaw = kg * (1.0 + kg0 * math.exp(-hs / kg1)) * sp**r
        gammas = 1.0
        nw = k0 * math.sqrt(hs) + k00
        mw = m0
        ns, ms = nw, max(mw, 1.0)
        g0s, f1s, f2s = _shape_factors(ns, ms)
        g0w, f1w, f2w = _shape_factors(nw, mw)
    else:
        # predominant swell
        epsu = (tp - tf) / (au - tf)
        rps = (1.0 - a20) * math.exp(-((epsu / a2) ** 2)) + a20
        hss = rps * hs
        hsw = math.sqrt(1.0 - rps**2) * hs
        tps = tp
        ns = k0 * math.sqrt(hs) + k00
        ms = m0
        nw = ns
        mw = m0 * (1.0 - b2 * math.exp(-hs / b3))
        s4 = s0 * (1.0 - math.exp(-hs / s1))
        g0s, f1s, f2s = _shape_factors(ns, ms)
        g0w, f1w, f2w = _shape_factors(nw, mw)
        tpw = ((g0w * hsw**2) / (16.0 * s4 * (0.4**nw))) ** (1.0 / (nw - 1.0))
        sf = (2.0 * math.pi / 9.81) * hs / tf**2
        gammaw = 1.0
        gammas = kg * (1.0 + kg0 * math.exp(-hs / kg1)) * sf**r * (1.0 + a3 * epsu)
    agammaw = (1.0 + f1w * math.log(gammaw) ** f2w) / gammaw
    agammas = (1.0 + f1s * math.log(gammas) ** f2s) / gammas
    pos = w > 0.0
    f = w[pos] / (2.0 * math.pi)

    def part(tpk: float, hsk: float, n: float, m: float, gam: float, g0: float, ag: float) -> Array:
        fn = f * tpk
        peak = np.exp(-((fn - 1.0) ** 2) / np.where(fn < 1.0, sig_a2, sig_b2))
        shape = fn ** (-n) * np.exp(-(n / m) * fn ** (-m))
        return np.asarray(g0 * ag * shape * gam**peak * (tpk * hsk**2 / 16.0) / (2.0 * math.pi))

    out[pos] = part(tpw, hsw, nw, mw, gammaw, g0w, agammaw) + part(
        tps, hss, ns, ms, gammas, g0s, agammas
    )
    if not np.all(np.isfinite(out)):
        raise ParameterError("Hs, w0", "outside the Torsethaugen spectrum's range (not real)")
    return out


def _check_params(kind: str, params: tuple[float, ...]) -> None:
    names = SPECTRA[kind]
    if len(params) != len(names):
        raise ParameterError(
            "params",
            f"spectrum {kind!r} takes {len(names)} ({', '.join(names)}), got {len(params)}",
        )
    for name, v in zip(names, params, strict=True):
        ok = math.isfinite(v) and (v >= 0.0 if name == "gamma" else v > 0.0)
        if not ok or v > 1e6:
            raise ParameterError(
                name,
                f"must be finite, {'>= 0' if name == 'gamma' else '> 0'} and <= 1e6, got {v!r}",
            )


def spectrum(kind: str, w: ArrayLike, params: ArrayLike) -> Array:
    """S(ω) (m² s) of a wave spectrum at the frequencies w (rad/s), as MSS computes it.

    Parameters
    ----------
    kind : str
        A key of :data:`SPECTRA`.
    w : array_like
        Frequencies (rad/s); S = 0 at ω ≤ 0.
    params : array_like
        The spectrum's parameters in the order of :data:`SPECTRA` (module doc).

    Returns
    -------
    ndarray
        S(ω), the shape of ``w``.

    Raises
    ------
    ParameterError
        For an unknown kind or a parameter that is not finite and positive.
    """
    if kind not in SPECTRA:
        raise ParameterError("spectrum", f"unknown {kind!r}; choose from {', '.join(SPECTRA)}")
    p = tuple(float(x) for x in np.atleast_1d(np.asarray(params, dtype=float)))
    _check_params(kind, p)
    wv = np.atleast_1d(np.asarray(w, dtype=float))
    if kind == "bretschneider":
        out = _ab(wv, p[0], p[1])
    elif kind == "pierson-moskowitz":
        out = _ab(wv, 8.1e-3 * G**2, 0.74 * (G / p[0]) ** 4)
    elif kind == "ittc-t0":
        out = _ab(wv, 487.0 * p[0] ** 2 / p[1] ** 4, 1949.0 / p[1] ** 4)
    elif kind == "ittc-t1":
        out = _ab(wv, 173.0 * p[0] ** 2 / p[1] ** 4, 691.0 / p[1] ** 4)
    elif kind == "ittc-tz":
        out = _ab(wv, 123.0 * p[0] ** 2 / p[1] ** 4, 495.0 / p[1] ** 4)
    elif kind == "jonswap-fetch":
        v10, fetch = p
        xt = G * fetch / v10**2
        w0 = 2.0 * math.pi * 3.5 * (G / v10) * xt**-0.33
        out = _jonswap_shape(wv, 0.076 * xt**-0.22, w0, 3.3)
    elif kind == "jonswap":
        hs, w0, gamma = p
        if gamma < 1.0 or gamma > 7.0:
            gamma = dnv_gamma(hs, w0)
        alpha = (5.0 / 16.0) * hs**2 * w0**4 / G**2
        out = (1.0 - 0.287 * math.log(gamma)) * _jonswap_shape(wv, alpha, w0, gamma)
    else:
        out = _torsethaugen(wv, p[0], p[1])
    return out.reshape(np.shape(w)) if np.ndim(w) else out


def spectral_moment(kind: str, params: ArrayLike, order: int = 0, w_max: float = 60.0) -> float:
    """The spectral moment m_n = ∫ ωⁿ S(ω) dω over (0, w_max] (composite Simpson, fine grid).

    Parameters
    ----------
    kind : str
        A key of :data:`SPECTRA`.
    params : array_like
        Its parameters.
    order : int
        n (0: the variance of the elevation, Hs²/16 for the spectra given by Hs).
    w_max : float
        Upper limit (rad/s); the ω⁻⁵ tail beyond 60 rad/s holds < 10⁻⁹ of m0 for any sea here.

    Returns
    -------
    float
        m_n.
    """
    w = np.linspace(1e-6, w_max, 600_001)
    y = w**order * spectrum(kind, w, params)
    dw = w[1] - w[0]
    return float(dw / 3.0 * (y[0] + y[-1] + 4.0 * y[1:-1:2].sum() + 2.0 * y[2:-1:2].sum()))


@dataclass(frozen=True)
class SeaState:
    """A sea: its spectrum, heading, spreading and how it is realised (SPEC §22).

    Parameters
    ----------
    kind : str
        Spectrum (:data:`SPECTRA`).
    params : tuple of float
        Its parameters.
    heading : float
        Mean direction the waves travel toward, from north, clockwise (rad, NED).
    spreading : bool
        Spread the energy over directions (cos², ±π/2 about the heading).
    components : int
        Frequencies N (the intervals of Δω = ``omega_max`` / N).
    directions : int
        Directions M with spreading (MSS's default 16).
    omega_max : float
        Highest frequency (rad/s).
    seed : int
        Seed of the frequencies, directions and phases.
    """

    kind: str = "jonswap"
    params: tuple[float, ...] = (1.0, 2.0 * math.pi / 7.0, 3.3)
    heading: float = 0.0
    spreading: bool = False
    components: int = 100
    directions: int = 16
    omega_max: float = 4.0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.kind not in SPECTRA:
            raise ParameterError("kind", f"unknown {self.kind!r}; choose from {', '.join(SPECTRA)}")
        _check_params(self.kind, tuple(float(x) for x in self.params))
        if not (math.isfinite(self.heading) and abs(self.heading) <= 100.0):
            raise ParameterError("heading", f"must be finite rad within ±100, got {self.heading!r}")
        for name, v, hi in (
            ("components", self.components, 5000),
            ("directions", self.directions, 360),
        ):
            if not (isinstance(v, int) and not isinstance(v, bool) and 2 <= v <= hi):
                raise ParameterError(name, f"must be a whole number in [2, {hi}], got {v!r}")
        if self.spreading and self.components * self.directions > MAX_COMPONENTS:
            raise ParameterError(
                "components",
                f"components × directions must be at most {MAX_COMPONENTS} (the step's cost "
                f"grows with it), got {self.components} × {self.directions}",
            )
        if not (math.isfinite(self.omega_max) and 0.1 <= self.omega_max <= 100.0):
            raise ParameterError(
                "omega_max", f"must be in [0.1, 100] rad/s, got {self.omega_max!r}"
            )
        if not (
            isinstance(self.seed, int)
            and not isinstance(self.seed, bool)
            and 0 <= self.seed < 2**63
        ):
            raise ParameterError("seed", f"must be a whole number in [0, 2**63), got {self.seed!r}")


@dataclass(frozen=True)
class WaveComponents:
    """The components of a realised sea (all arrays of one length).

    Attributes
    ----------
    omega, k, amplitude, heading, phase : ndarray
        Frequency (rad/s), wavenumber ω²/g (1/m), amplitude (m), direction of travel (rad),
        phase (rad).
    """

    omega: Array
    k: Array
    amplitude: Array
    heading: Array
    phase: Array

    @property
    def variance(self) -> float:
        """Σ a²/2: the elevation's variance over a long time (m²)."""
        return float(0.5 * np.sum(self.amplitude**2))


def realise(sea: SeaState) -> WaveComponents:
    """The components of a sea, as ``waveDirectionalSpectrum.m`` draws them (module doc).

    Parameters
    ----------
    sea : SeaState
        The sea.

    Returns
    -------
    WaveComponents
        N (or N × M with spreading) components.
    """
    rng = np.random.default_rng(sea.seed)
    n = sea.components
    dw = sea.omega_max / n
    omega = (np.arange(n) + 0.5) * dw + (rng.random(n) - 0.5) * dw
    s = spectrum(sea.kind, omega, sea.params)
    if sea.spreading:
        m = sea.directions
        dmu = math.pi / (m - 1)
        mu = -0.5 * math.pi + np.arange(m) * dmu + (rng.random(m) - 0.5) * dmu
        mu = np.clip(mu, -0.5 * math.pi, 0.5 * math.pi)
        spread = (2.0 / math.pi) * np.cos(mu) ** 2
        # normalised so that the components carry the spectrum's energy, Σ M Δμ = 1 (MSS
        # normalises by the trapezoid over the drawn directions, and its M points of width
        # Δμ = π/(M − 1) then carry M/(M − 1) of it: 7 % too much at 16 directions)
        spread = spread / float(np.sum(spread) * dmu)
        amp = np.sqrt(2.0 * np.outer(s, spread) * dw * dmu).ravel()
        # each direction its own frequency in the interval (MSS repeats one per interval:
        # components of one frequency then add up at a point to one wave of random height, and
        # a point's variance scatters as with N components, not N × M)
        om = np.repeat(omega, m) + (rng.random(n * m) - 0.5) * dw
        om[::m] = omega
        om = np.clip(om, np.repeat(np.arange(n) * dw, m), np.repeat(np.arange(1, n + 1) * dw, m))
        head = sea.heading + np.tile(mu, n)
    else:
        amp = np.sqrt(2.0 * s * dw)
        om = omega
        head = np.full(n, float(sea.heading))
    phase = rng.random(om.size) * 2.0 * math.pi
    return WaveComponents(om, om**2 / G, amp, head, phase)


def _theta(c: WaveComponents, x: ArrayLike, y: ArrayLike, t: ArrayLike) -> Array:
    xa, ya, ta = (np.asarray(v, dtype=float)[..., None] for v in (x, y, t))
    along = xa * np.cos(c.heading) + ya * np.sin(c.heading)
    return np.asarray(c.k * along - c.omega * ta + c.phase)


def elevation(c: WaveComponents, x: ArrayLike, y: ArrayLike, t: ArrayLike) -> Array:
    """Surface elevation ζ = Σ a cos θ (m, up positive) at (x, y) (m, NED) and time t (s).

    Parameters
    ----------
    c : WaveComponents
        The sea's components.
    x, y, t : array_like
        Broadcastable positions and times.

    Returns
    -------
    ndarray
        ζ with the broadcast shape of (x, y, t).
    """
    return np.asarray(np.sum(c.amplitude * np.cos(_theta(c, x, y, t)), axis=-1))


def kinematics(
    c: WaveComponents, x: ArrayLike, y: ArrayLike, z: ArrayLike, t: ArrayLike
) -> tuple[Array, Array]:
    """Linear deep-water particle velocity and acceleration in NED at depth z ≥ 0.

    Parameters
    ----------
    c : WaveComponents
        The sea's components.
    x, y, z, t : array_like
        Broadcastable positions (m, NED, z down from the mean surface) and times (s).

    Returns
    -------
    (ndarray, ndarray)
        Velocity and acceleration, shape (..., 3), (north, east, down).
    """
    th = _theta(c, x, y, t)
    decay = np.exp(-c.k * np.maximum(np.asarray(z, dtype=float)[..., None], 0.0))
    aw = c.amplitude * c.omega * decay
    aww = aw * c.omega
    ch, sh = np.cos(c.heading), np.sin(c.heading)
    cth, sth = np.cos(th), np.sin(th)
    vel = np.stack(
        [np.sum(aw * cth * ch, -1), np.sum(aw * cth * sh, -1), -np.sum(aw * sth, -1)], axis=-1
    )
    acc = np.stack(
        [np.sum(aww * sth * ch, -1), np.sum(aww * sth * sh, -1), np.sum(aww * cth, -1)], axis=-1
    )
    return vel, acc


def spheroid_rao(
    semi_axes: tuple[float, float],
    depth: float,
    omega: ArrayLike,
    beta: ArrayLike,
    rho: float = 1025.0,
    g: float = G,
) -> Array:
    """First-order Froude-Krylov loads on a submerged prolate spheroid per metre of amplitude.

    The closed forms of SPEC §22.2 for a level hull at depth ``depth`` (its centre), a wave of
    frequency ω travelling at β relative to the hull's axis (0: from astern, along the axis):
    with k = ω²/g, c = √(a² − b²), λ = k c cos β, P = ρ g k V Φ(λ²) e^{−k z_n} and
    Q = ρ g k² V c² Ψ(λ²) e^{−k z_n}, the load is Re[X e^{iθ}] for the incident phase θ at the
    centre, with X = (−i P cos β, −i P sin β, P, 0, −i Q cos β, Q cos β sin β) in the hull's
    axes (x forward, y starboard, z down). Long waves: P → ρ V ω², the particle acceleration's
    amplitude times the displaced mass.

    Parameters
    ----------
    semi_axes : (float, float)
        a > b > 0 (m).
    depth : float
        z_n > 0 (m).
    omega, beta : array_like
        Frequencies (rad/s) and relative headings (rad).
    rho, g : float
        Water density (kg/m³; MSS's 1025) and gravity (m/s²).

    Returns
    -------
    ndarray, complex, shape (6, len(omega), len(beta))
        X per degree of freedom (N/m, N m/m).

    Raises
    ------
    ParameterError
        For axes that are not a > b > 0 or a depth that is not > 0.
    """
    a, b = (float(v) for v in semi_axes)
    if not (math.isfinite(a) and math.isfinite(b) and a > b > 0.0):
        raise ParameterError("semi_axes", f"must be a > b > 0 m, got {semi_axes!r}")
    if not (math.isfinite(depth) and depth > 0.0):
        raise ParameterError("depth", f"must be > 0 m (submerged), got {depth!r}")
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    bt = np.atleast_1d(np.asarray(beta, dtype=float))
    k = w**2 / g
    c2 = a * a - b * b
    vol = 4.0 / 3.0 * math.pi * a * b * b
    decay = np.exp(-k * depth)
    cb, sb = np.cos(bt), np.sin(bt)
    lam2 = c2 * np.outer(k * k, cb * cb)
    phi = np.empty_like(lam2)
    psi = np.empty_like(lam2)
    for idx, mu in np.ndenumerate(lam2):
        phi[idx], psi[idx] = shape_factors(float(mu))
    P = rho * g * (k * vol * decay)[:, None] * phi
    Q = rho * g * (k * k * vol * c2 * decay)[:, None] * psi
    X = np.zeros((6, w.size, bt.size), dtype=complex)
    X[0] = -1j * P * cb
    X[1] = -1j * P * sb
    X[2] = P
    X[4] = -1j * Q * cb
    X[5] = Q * cb * sb
    return X


#: How a sea acts on the hull: ``relative`` (the particle velocity enters the relative
#: velocity, so drag, lift, fins and propeller see it and the added mass its acceleration,
#: plus the Froude-Krylov loads) or ``loads`` (the first-order loads only, as MSS's force RAOs:
#: Froude-Krylov and, optionally, the long-wave diffraction M_A u̇).
MODELS = ("relative", "loads")


@dataclass(frozen=True)
class WaveLoads:
    """A sea acting on a submerged hull (SPEC §22.2): the environment's ``waves``.

    Parameters
    ----------
    sea : SeaState
        The sea.
    model : str
        One of :data:`MODELS`.
    froude_krylov : bool
        Apply the Froude-Krylov force and moment of the hull's spheroid.
    diffraction : bool
        With ``model = "loads"``: add the long-wave diffraction load M_A u̇ (the relative
        model has it through the added mass).
    resync : int
        Steps between fresh computations of the components' phasors (between them each is
        advanced by a series, :mod:`vfoadr.core.sea`).
    """

    sea: SeaState = field(default_factory=SeaState)
    model: str = "relative"
    froude_krylov: bool = True
    diffraction: bool = True
    resync: int = 256
    #: Gravity of the wave kinematics (the spectra's).
    g: ClassVar[float] = G
    #: How the plant's row holds it (:func:`vfoadr.core.rigid_body.pack`): a sea block.
    packed_as: ClassVar[str] = "waves"

    def __post_init__(self) -> None:
        if not isinstance(self.sea, SeaState):
            raise ParameterError("sea", f"must be a SeaState, got {type(self.sea).__name__}")
        if self.model not in MODELS:
            raise ParameterError("model", f"must be one of {', '.join(MODELS)}, got {self.model!r}")
        for name in ("froude_krylov", "diffraction"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(name, f"must be true or false, got {getattr(self, name)!r}")
        r = self.resync
        if not (isinstance(r, int) and not isinstance(r, bool) and 1 <= r <= 1_000_000):
            raise ParameterError("resync", f"must be a whole number in [1, 1000000], got {r!r}")

    @cached_property
    def components(self) -> WaveComponents:
        """The sea's realised components (:func:`realise`)."""
        return realise(self.sea)


def sea_at_hull(
    loads: WaveLoads,
    semi_axes: tuple[float, float],
    rho: float,
    t: ArrayLike,
    eta: ArrayLike,
) -> dict[str, Array]:
    """The sea at a hull along a trajectory: elevation above it, head and first-order loads.

    Computed afresh at each sample from the realisation (:func:`vfoadr.core.sea.exact_sums`,
    the equations the loop advances step by step), for figures and checks of a run.

    Parameters
    ----------
    loads : WaveLoads
        The sea and its model.
    semi_axes : (float, float)
        The hull's spheroid, a > b (m).
    rho : float
        Water density (kg/m³).
    t : array_like, shape (n,)
        Times (s).
    eta : array_like, shape (n, 6)
        Poses (NED, rad).

    Returns
    -------
    dict of str to ndarray
        ``elevation`` (n,): ζ above the hull's centre (m, up); ``head`` (n,): the incident
        wave's pressure head at the centre (m); ``force`` and ``moment`` (n, 3): the
        Froude-Krylov force and moment in {B} (N, N m); ``velocity`` (n, 3): the particle
        velocity at the centre in {n} (m/s).
    """
    c = loads.components
    blk = sea_core.block(
        c.omega, c.k, c.amplitude, c.heading, c.phase, semi_axes, rho, loads.g, loads.resync
    )
    ts = np.atleast_1d(np.asarray(t, dtype=float))
    poses = np.asarray(eta, dtype=float).reshape(-1, 6)
    n = ts.size
    out = {
        "elevation": np.asarray(elevation(c, poses[:, 0], poses[:, 1], ts), dtype=float),
        "head": np.empty(n),
        "force": np.empty((n, 3)),
        "moment": np.empty((n, 3)),
        "velocity": np.empty((n, 3)),
    }
    for i in range(n):
        s = sea_core.exact_sums(blk, float(ts[i]), poses[i])
        phi, th, psi = poses[i, 3:6]
        r = rotation(
            math.cos(phi), math.sin(phi), math.cos(th), math.sin(th), math.cos(psi), math.sin(psi)
        )
        rot = np.array(r).reshape(3, 3)
        out["velocity"][i] = s[0:3]
        out["force"][i] = rot.T @ s[6:9]
        out["moment"][i] = rot.T @ s[9:12]
        out["head"][i] = s[12]
    return out
