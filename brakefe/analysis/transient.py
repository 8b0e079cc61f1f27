"""Does it really squeal? The reduced brake in time, with contact loss and nonlinear friction.

The complex eigenvalue analysis linearises two things about the steady sliding state: every
lining spring carries tension as well as compression, and the friction force is mu(V) times a
normal force that may become negative. Here each virtual contact element n (the grid of the
linear matrices, the same modal rows) carries

    N_n = max(N0_n - k k_n g_n, 0)                       (compression only about the preload,
                                                          its corner rounded over delta N0)
    F_n = mu(|v_n|) N_n v_n / sqrt(|v_n|^2 + eps^2)      (friction on the lining, regularised)

with g_n = r_n q the opening of the element (rotor minus lining, radial), N0_n = p A_n the
steady normal force of the brake pressure p (``damping.lining_pressure``), k_n = E_r A_n / h_n
its spring and k the lining scale of Eq. 12, v_n = (s V + t_n q') e_theta + (z_n q') e_z the
rotor's velocity relative to the lining (s = +1 counter-clockwise), mu(v) the friction law of the
case (:class:`FrictionLaw`) and eps the smoothing speed. The generalised forces of the steady
state (N0 and its friction) are balanced by the actuation and taken out, so q = 0 is the steady
sliding state and

    q'' + D_m q' + K_s q = R^T (N - N0) - T^T (F_t - F_t0) - Z^T F_z,

K_s every stiffness term of the reduced model but the lining springs and friction (modes or
projected structure, supports), D_m its modal damping (``drum_damping``, ``shoe_damping``).
For small motion (every element closed, eps << V) the right-hand side is -(k A1 + mu k B1) q
- (D_slope + mu D1) q' of the linear model (:mod:`brakefe.rom.damping`), exactly up to
(eps / V)^2 (the rounded corner of the lift-off does not reach the steady state): tested on the
Jacobian at q = 0 (:meth:`ContactModel.jacobian`).

Time integration (:func:`integrate`): by default exponential time differencing, ETDRK4 of Cox &
Matthews (:mod:`brakefe.analysis.exponential`) on y' = L y + N(y), L the linearisation at the
steady state (every mode of the basis, integrated exactly by its exponential) and N the
remainder (:meth:`ContactModel.remainder`: contact loss, friction beyond its linearisation), at a
fixed step, by default the output interval. Why: the explicit pairs of scipy are held to the
basis' highest mode (9.3 kHz on the nominal 200 coupled modes: ~11 steps a period at rtol
1e-5 while every element slides) and, through contact loss, to the lift-off corner (DOP853 at
rtol 1e-5: 14,477 right-hand sides per 5 ms of saturated motion on the nominal brake, ETDRK4 at
25 us 800); implicit methods pay a dense Jacobian (M N^2) and a Newton iteration (Radau at 1e-6
on the coarse brake: 144,906 right-hand sides and 13,546 LU decompositions for 0.05 s, 83 s,
against RK45's 21,902 in 4.2 s). Measured error of ETDRK4 against DOP853 at rtol 1e-11 over 2 ms
from a fifth of the contact open (coarse brake, mu = 0.3): 3.9e-4, 8.4e-5, 2.5e-5 of the motion
at 20, 10, 5 us (about second order: the lift-off corner is rounded to a continuous slope only);
over 5 ms of the nominal brake's saturated motion (openings to 3.5 x lift-off) 6.7e-4, 6.0e-5,
6.8e-6 at 25, 12.5, 6.25 us (near fourth order). The nominal limit cycles at the default step
(26.8 us) and at half of it agree to 0.6 % (mu = 0.3) and 2.5 % (mu = 0.45) in the largest
opening, 1 % in the surface velocity, 0.1 dB (``benchmarks/transient.py --check-step``). Past
saturation the coarse brake's motion is irregular: the statistics of a run (open fraction,
surface velocity) then differ between integrators and steps by ~20 % (0.25-0.36 open, 121-123 dB
at mu = 0.3 for ETDRK4 at 25, 12.5, 6.25 us, RK45 at 1e-5 and DOP853 at 1e-8), the spread of a
finite window of chaotic motion, not of the step.
The adaptive methods of :func:`scipy.integrate.solve_ivp` remain (``method``): RK45 and DOP853,
and LSODA with this module's analytic Jacobian, which switches to BDF where an element sticks
(|v| ~ eps, at low sliding speeds: d F / d v = mu N / eps). Lift-off is a corner of the force,
rounded over delta N0 (:data:`CONTACT_SMOOTHING`); with the corner itself RK45 took 23,858 and
LSODA 129,646 right-hand sides for 0.05 s of the coarse brake, against 21,902 and 81,430.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np
import scipy.integrate as si
import scipy.linalg as sla

from brakefe.analysis.exponential import etdrk4
from brakefe.params import Case, CaseError, Damping
from brakefe.rom.reduction import Reduction
from brakefe.wording import ROTOR, stators

__all__ = ["FrictionLaw", "ContactModel", "contact_model", "Transient", "integrate", "TransientSummary",
           "summarise", "linear_roots", "check_preload", "start_state", "TransientJob", "run_transient", "transient_study", "METHODS", "SMOOTHING_SPEED", "CONTACT_SMOOTHING", "STRUCTURAL_DAMPING", "LINEARISED_FRICTION"]

#: Default smoothing speed eps of the friction direction [m/s] (the regularisation of the sign of
#: the sliding velocity: |F| = mu N |v| / sqrt(|v|^2 + eps^2)).
SMOOTHING_SPEED = 1e-3
#: Damping terms of the reduced model kept as they are (material damping).
STRUCTURAL_DAMPING = ("drum_damping", "shoe_damping", "damping")
#: Damping and stiffness terms the contact forces replace (their linearisation).
LINEARISED_FRICTION = ("velocity_slope", "velocity_slope_absolute", "slip")
_CONTACT_TERMS = ("lining", "friction")
#: Default delta of the lift-off: the corner of max(x, 0), x = N0 - k k_n g the linear force,
#: rounded by a parabola over |x| <= delta N0, a transition over 2 delta of the lift-off opening;
#: N = x exactly elsewhere, so the steady state's linearisation is the linear model's whatever
#: delta. The corner itself (delta = 0) stops an adaptive method at every lift-off and
#: touch-down of every element (module docstring).
CONTACT_SMOOTHING = 0.05


@dataclass(frozen=True)
class FrictionLaw:
    """mu(v) of the case's law at the friction value mu, for sliding speeds v >= 0 [m/s]:
    mu phi(v) (``linear``, ``stribeck``: :meth:`brakefe.params.Damping.phi`), or
    mu + (d mu / d v)(v - V) (``absolute_slope``). A law that would fall below zero far from V is
    cut at zero (friction does not push).

    Attributes
    ----------
    damping
        The case's ``[damping]`` section (the law, its constants, the sliding speed V).
    mu
        The friction value at V.
    """

    damping: Damping
    mu: float

    @property
    def speed(self) -> float:
        """V, the sliding speed [m/s]."""
        return self.damping.sliding_speed

    def __call__(self, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """mu(v) and d mu / d v at the speeds ``v`` (arrays)."""
        v = np.asarray(v, dtype=float)
        d = self.damping
        if d.friction_law == "absolute_slope":
            value, slope = self.mu + d.friction_velocity_slope * (v - d.sliding_speed), \
                np.full_like(v, d.friction_velocity_slope)
        else:
            value, slope = self.mu * d.phi(v), self.mu * d.phi_slope(v)
        cut = value < 0.0
        return np.where(cut, 0.0, value), np.where(cut, 0.0, slope)


@dataclass(frozen=True, eq=False)
class ContactModel:
    """The reduced brake with compression-only lining springs and the friction law at each
    contact element (module docstring).

    Attributes
    ----------
    stiffness
        K_s (N, N) [1/s^2]: the model's stiffness without the lining springs and friction.
    damping
        D_m (N, N) [1/s]: its material damping.
    rows
        (3, M, N): opening r, tangential t and axial z rows of the contact elements [m per unit q].
    rotor
        (M, N): the rotor's radial displacement at the elements [m per unit q] (its surface
        velocity, the sound estimate).
    spring
        k k_n (M,) [N/m] (per unit modal mass: q is mass-normalised).
    preload
        N0_n = p A_n (M,) [N].
    area
        A_n (M,) [m^2] (the sound estimate's surface).
    law
        The friction law at the model's mu.
    sense
        s = +1 (counter-clockwise rotation) or -1.
    smoothing
        eps [m/s].
    contact_smoothing
        delta: the lift-off corner of max(x, 0) of the normal force rounded over |x| <= delta N0
        (0: the corner itself; < 1, so that the steady state, x = N0, is on the linear branch).
    """

    stiffness: np.ndarray
    damping: np.ndarray
    rows: np.ndarray
    rotor: np.ndarray
    spring: np.ndarray
    preload: np.ndarray
    area: np.ndarray
    law: FrictionLaw
    sense: float
    smoothing: float = SMOOTHING_SPEED
    contact_smoothing: float = CONTACT_SMOOTHING

    @property
    def n(self) -> int:
        """N: the number of modal coordinates."""
        return int(self.stiffness.shape[0])

    @property
    def opening(self) -> np.ndarray:
        """g at which each element lifts off, N0 / (k k_n) (M,) [m]."""
        return self.preload / self.spring

    def _normal(self, linear: np.ndarray, shape=(-1,)) -> tuple[np.ndarray, np.ndarray]:
        """N and dN / d(linear) of the compression-only spring from the linear force
        x = N0 - k k_n g: max(x, 0) with its corner rounded over |x| <= d = delta N0 by the
        parabola (x + d)^2 / (4 d) (continuous slope; N = x exactly for x >= d)."""
        d = self.contact_smoothing * self.preload.reshape(shape)
        if self.contact_smoothing == 0:
            return np.maximum(linear, 0.0), (linear >= 0.0) * 1.0
        blend = np.clip(linear + d, 0.0, 2.0 * d)
        inside = np.abs(linear) <= d
        normal = np.where(inside, blend ** 2 / (4.0 * d), np.maximum(linear, 0.0))
        slope = np.where(inside, blend / (2.0 * d), (linear > 0.0) * 1.0)
        return normal, slope

    @functools.cached_property
    def _steady(self) -> tuple[np.ndarray, np.ndarray]:
        """N(0) and F_t(0) (M,) of the steady sliding state: taken out of every force."""
        v = self.law.speed
        n0 = self._normal(self.preload)[0]
        return n0, self.sense * float(self.law(np.array(v))[0]) * v / math.hypot(v, self.smoothing) * n0

    def contact(self, q: np.ndarray, qd: np.ndarray) -> dict[str, np.ndarray]:
        """Per element: opening g, normal force N, relative velocities v_t, v_z and friction
        forces F_t, F_z (each (M,), or (M, K) for K states)."""
        return self._elements(self.rows[0] @ q, self.sense * self.law.speed + self.rows[1] @ qd, self.rows[2] @ qd)

    def _elements(self, g: np.ndarray, vt: np.ndarray, vz: np.ndarray) -> dict[str, np.ndarray]:
        """:meth:`contact` from the openings and relative velocities."""
        shape = (-1,) + (1,) * (g.ndim - 1)
        normal = self._normal(self.preload.reshape(shape) - self.spring.reshape(shape) * g, shape)[0]
        speed = np.hypot(vt, vz)
        mu, _ = self.law(speed)
        scale = mu * normal / np.sqrt(speed ** 2 + self.smoothing ** 2)
        return {"g": g, "normal": normal, "vt": vt, "vz": vz, "ft": scale * vt, "fz": scale * vz}

    def force(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """The generalised contact force (N,): R^T (N - N0) - T^T (F_t - F_t0) - Z^T F_z."""
        c = self.contact(q, qd)
        n0, ft0 = self._steady
        r, t, z = self.rows
        return r.T @ (c["normal"] - n0) - t.T @ (c["ft"] - ft0) - z.T @ c["fz"]

    def rhs(self, time: float, y: np.ndarray) -> np.ndarray:
        """d/dt (q, q') of the state y = (q, q')."""
        n = self.n
        q, qd = y[:n], y[n:]
        return np.concatenate([qd, self.force(q, qd) - self.stiffness @ q - self.damping @ qd])

    def _derivatives(self, c: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Per element, the derivatives of N, F_t, F_z by g, v_t, v_z at the state ``c`` of
        :meth:`contact` (the kink of a lifting element taken on its closed side)."""
        dn_dg = -self.spring * self._normal(self.preload - self.spring * c["g"])[1]
        speed = np.hypot(c["vt"], c["vz"])
        mu, dmu = self.law(speed)
        w = np.sqrt(speed ** 2 + self.smoothing ** 2)
        # F_a = h N v_a with h = mu(|v|) / w, w = sqrt(|v|^2 + eps^2): d h / d v_b = dh v_b,
        # dh = (d h / d|v|) / |v| = dmu / (|v| w) - mu / w^3
        h = mu / w
        dh = dmu / (np.maximum(speed, 1e-300) * w) - mu / w ** 3
        normal = c["normal"]
        return {"n_g": dn_dg, "t_g": h * c["vt"] * dn_dg, "z_g": h * c["vz"] * dn_dg,  # through N only
                "t_t": normal * (h + dh * c["vt"] ** 2), "t_z": normal * dh * c["vt"] * c["vz"],
                "z_z": normal * (h + dh * c["vz"] ** 2)}

    def jacobian(self, time: float, y: np.ndarray) -> np.ndarray:
        """d rhs / d y (2N, 2N), analytic (the kink of a lifting element taken on its closed side
        at g = N0 / (k k_n) exactly)."""
        n = self.n
        r, t, z = self.rows
        d = self._derivatives(self.contact(y[:n], y[n:]))
        dq = r.T @ (d["n_g"][:, None] * r) - t.T @ (d["t_g"][:, None] * r) - z.T @ (d["z_g"][:, None] * r)
        dqd = -(t.T @ (d["t_t"][:, None] * t + d["t_z"][:, None] * z) + z.T @ (d["t_z"][:, None] * t + d["z_z"][:, None] * z))
        jac = np.zeros((2 * n, 2 * n))
        jac[:n, n:] = np.eye(n)
        jac[n:, :n] = dq - self.stiffness
        jac[n:, n:] = dqd - self.damping
        return jac

    def energy(self, y: np.ndarray) -> float:
        """The mechanical energy of a state (q is mass-normalised): kinetic, K_s and the
        compression-only springs' [J] (zero-friction, undamped motion conserves it)."""
        n = self.n
        q, qd = y[:n], y[n:]
        g = self.rows[0] @ q
        # U(g) = -int_0^g (N - N(0)) dg' = (P(x) - P(x0)) / (k k_n) + N(0) g, x = N0 - k k_n g,
        # P the antiderivative of N(x)
        x0 = self.preload
        x = x0 - self.spring * g
        springs = (self._antiderivative(x) - self._antiderivative(x0)) / self.spring + self._steady[0] * g
        return float(0.5 * qd @ qd + 0.5 * q @ (self.stiffness @ q) + springs.sum())

    def _antiderivative(self, x: np.ndarray) -> np.ndarray:
        """P(x) = int_{-inf}^x N(x') dx' of :meth:`_normal`."""
        d = self.contact_smoothing * self.preload
        if self.contact_smoothing == 0:
            return 0.5 * np.maximum(x, 0.0) ** 2
        blend = np.clip(x + d, 0.0, 2.0 * d)
        return np.where(x > d, 0.5 * x ** 2 + d ** 2 / 6.0, blend ** 3 / (12.0 * d))

    def linear_first_order(self) -> np.ndarray:
        """The first-order matrix L of the linearisation at q = 0 (2N, 2N)."""
        return self.jacobian(0.0, np.zeros(2 * self.n))

    @functools.cached_property
    def _single(self) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
        """The contact rows in single precision, (3, M, N) and their transpose (N, 3M) C-ordered,
        and the elements' derivatives at the steady state."""
        rows = self.rows.astype(np.float32)
        return rows, np.ascontiguousarray(rows.reshape(-1, self.n).T), \
            self._derivatives(self.contact(np.zeros(self.n), np.zeros(self.n)))

    def remainder(self, y: np.ndarray) -> np.ndarray:
        """N(y) = rhs(y) - L y: what the contact loss and the friction law add to the
        linearisation (O(|y|^2) at the steady state), formed element by element (each element's
        forces less their linearisation) and projected in single precision: its error is of the
        order of 1e-6 of the remainder itself (whose linear part, the motion's bulk, L carries in
        double), half the memory traffic of the two products with the M x N rows."""
        n = self.n
        rows, projection, d = self._single
        g = (rows[0] @ y[:n].astype(np.float32)).astype(float)
        vt, vz = (rows[1:].reshape(-1, n) @ y[n:].astype(np.float32)).astype(float).reshape(2, -1)
        c = self._elements(g, self.sense * self.law.speed + vt, vz)
        n0, ft0 = self._steady
        rn = c["normal"] - n0 - d["n_g"] * g
        rt = c["ft"] - ft0 - (d["t_g"] * g + d["t_t"] * vt + d["t_z"] * vz)
        rz = c["fz"] - (d["z_g"] * g + d["t_z"] * vt + d["z_z"] * vz)
        out = np.zeros(2 * n)
        out[n:] = projection @ np.concatenate([rn, -rt, -rz]).astype(np.float32)
        return out


def check_preload(case: Case) -> None:
    """Refuse a case without the brake pressure a transient needs (before any FE work).

    Raises
    ------
    CaseError
        ``damping.lining_pressure`` is not > 0: there is no preload to lose.
    """
    p = case.damping.lining_pressure
    if not p > 0:
        kind = case.brake.kind
        raise CaseError(f"damping.lining_pressure = {p!r}: a transient needs the brake pressure (> 0 Pa, e.g. --set "
                        f"damping.lining_pressure=5e5) that holds the {stators(kind)} on the {ROTOR[kind]}: each "
                        "contact element carries N0 = p A_n and lifts off when its spring has given it back")


def contact_model(reduction: Reduction, case: Case, mu: float, smoothing: float = SMOOTHING_SPEED) -> ContactModel:
    """The nonlinear reduced brake of ``reduction`` (either basis, the damping terms of ``case``)
    at the friction value ``mu`` (the law of ``case.damping``, the preload of its brake pressure).

    Raises
    ------
    CaseError
        Without a brake pressure (:func:`check_preload`).
    ValueError
        A reduction without tangential and axial contact rows, or damping terms of unknown
        kind.
    """
    check_preload(case)
    p = case.damping.lining_pressure
    contact = reduction.contact
    if contact.tangential is None or contact.axial is None:
        raise ValueError("this reduction keeps no tangential and axial contact rows")
    if not smoothing > 0:
        raise ValueError(f"smoothing = {smoothing!r}: must be > 0 m/s")
    model = reduction.model
    unknown = [t.name for t in (() if model.damping is None else model.damping.terms)
               if t.name not in STRUCTURAL_DAMPING + LINEARISED_FRICTION]
    if unknown:
        raise ValueError(f"damping terms {unknown}: neither material damping {STRUCTURAL_DAMPING} nor the friction "
                         f"law's linearisation {LINEARISED_FRICTION}, which the contact forces replace")
    values = {**model.values, "mu": float(mu)}
    stiffness = sum((t.coefficient(values) * t.matrix for t in model.operator.terms if t.name not in _CONTACT_TERMS),
                    np.zeros((model.n, model.n)))
    damping = np.zeros((model.n, model.n))
    if model.damping is not None:
        damping = sum((t.coefficient(values) * t.matrix for t in model.damping.terms
                       if t.name in STRUCTURAL_DAMPING), damping)
    grid = contact.grid
    rows = np.stack([contact.gap, contact.tangential, contact.axial])
    sense = 1.0 if case.placement.rotation == "ccw" else -1.0
    return ContactModel(stiffness, damping, rows, contact.rotor_radial, values["k"] * grid.stiffness, p * grid.area,
                        grid.area, FrictionLaw(case.damping, float(mu)), sense, smoothing)


@dataclass(frozen=True, eq=False)
class Transient:
    """A time history of the nonlinear reduced brake.

    Attributes
    ----------
    time
        Output times (K,) [s].
    states
        (2N, K): q and q' at those times.
    mu
        Friction value.
    stats
        Integrator statistics (right-hand side and Jacobian evaluations, LU decompositions).
    """

    time: np.ndarray
    states: np.ndarray
    mu: float
    stats: dict = field(default_factory=dict)


#: Integrators of :func:`integrate`: exponential time differencing at a fixed step, and the
#: adaptive methods of :func:`scipy.integrate.solve_ivp` (module docstring).
METHODS = ("ETD4", "RK45", "DOP853", "LSODA", "Radau")


def integrate(model: ContactModel, y0: np.ndarray, duration: float, sample_rate: float,
              rtol: float = 1e-5, atol: float | None = None, method: str = "ETD4",
              step: float | None = None) -> Transient:
    """Integrate the model from the state ``y0`` over ``duration`` [s], output at ``sample_rate``
    [Hz], by ``method`` (module docstring): ``"ETD4"``, exponential time differencing
    (:mod:`brakefe.analysis.exponential`: the linearisation exact, the remainder to fourth order)
    at the largest step <= ``step`` [s] that divides the output interval (default: the output
    interval), or an adaptive method of :func:`scipy.integrate.solve_ivp` at ``rtol`` and
    ``atol`` (RK45 while every element slides, LSODA where elements stick).

    ``atol`` defaults to 1e-9 of the largest opening threshold for the displacements, scaled by
    the highest modal frequency for the velocities (per unit modal mass).
    """
    if not duration > 0 or not sample_rate > 0:
        raise ValueError(f"duration = {duration!r} s, sample_rate = {sample_rate!r} Hz: both must be > 0")
    if method not in METHODS:
        raise ValueError(f"method = {method!r}: one of {METHODS}")
    n = model.n
    times = np.arange(0.0, duration * (1 + 1e-12), 1.0 / sample_rate)
    if method == "ETD4":
        interval = 1.0 / sample_rate
        if step is not None and not step > 0:
            raise ValueError(f"step = {step!r}: must be > 0 s")
        every = 1 if step is None else max(1, math.ceil(interval / step * (1 - 1e-12)))
        try:
            states = etdrk4(model.linear_first_order(), model.remainder, y0, interval / every, times.size - 1, every)
        except FloatingPointError as err:
            raise RuntimeError(f"time integration failed: {err}; take a smaller step") from None
        steps = (times.size - 1) * every
        return Transient(times, states, model.law.mu, {"nfev": 4 * steps, "njev": 1, "nlu": 0, "steps": steps,
                                                        "step_s": interval / every})
    if atol is None:
        scale = float(np.max(model.opening) / max(np.abs(model.rows[0]).max(), 1e-300))
        w = math.sqrt(max(float(np.max(np.diag(model.stiffness))), 1.0))
        atol = np.concatenate([np.full(n, 1e-9 * scale), np.full(n, 1e-9 * scale * w)])
    implicit = method in ("LSODA", "Radau", "BDF")
    out = si.solve_ivp(model.rhs, (0.0, times[-1]), y0, method=method, t_eval=times, rtol=rtol, atol=atol,
                       **({"jac": model.jacobian} if implicit else {}))
    if out.status < 0:
        raise RuntimeError(f"time integration failed at t = {out.t[-1] if out.t.size else 0.0:.6g} s: {out.message}")
    return Transient(out.t, out.y, model.law.mu, {"nfev": int(out.nfev), "njev": int(out.njev), "nlu": int(out.nlu)})


@dataclass(frozen=True)
class TransientSummary:
    """What a transient says about the instabilities of the linear analysis at its mu.

    Attributes
    ----------
    mu
        Friction value.
    state
        ``"decays"``, ``"limit_cycle"``, ``"irregular"`` (saturated by contact loss: the mean
        envelope of the last quarter within 4 :data:`SATURATION_TOL` of the third's, but not
        steady within :data:`SATURATION_TOL`; several roots share the motion) or ``"grows"``
        (still growing at the end: a longer run is needed). ``"decays"``: the RMS opening over
        windows falls, its least-squares trend by more than :data:`SATURATION_TOL` over the run; ``"limit_cycle"``: it saturates with contact
        loss, steady within :data:`SATURATION_TOL` over the last quarter (:attr:`decays`,
        :attr:`limit_cycle`).
    dominant_frequency_hz
        The strongest line of the opening spectrum over the last quarter [Hz].
    modes
        Per unstable root of the linear model (growth rate > 0, frequency above
        :data:`MIN_FREQUENCY_HZ`): ``frequency_hz``,
        ``cea_growth_rate`` (Re lambda [1/s]), ``linear_growth_rate`` (fitted to its modal
        amplitude over the second half of the linear regime, :data:`LINEAR_REGIME` [1/s]; NaN if
        that is shorter than two of its periods) and
        ``energy_share`` (of the modal energy over the last quarter), ranked by energy.
    max_opening, open_fraction
        Largest opening over the last quarter relative to the lift-off opening; the fraction of
        time each element is open there (M,).
    loudest
        The element that opens most over the last quarter (its opening's spectrum is the one
        analysed).
    rms_rotor_velocity
        RMS radial velocity of the rotor's friction surface over the last quarter [m/s].
    sound_power_level_db
        An estimate, not a prediction: 10 log10(W / 1e-12 W), W = rho c S sigma <v^2> with S the
        area the contact grid samples of the rotor's friction surface (the lining footprints),
        air (rho c = 413 Pa s/m) and radiation efficiency sigma = 1 (an upper bound above the
        coincidence frequency).
    envelope_time, envelope
        The RMS opening over all elements per window (relative to the lift-off opening) and the
        windows' mid times [s].
    spectrum_hz, spectrum
        The amplitude spectrum (Hann window) of the opening of the element that opens most, over
        the last quarter [Hz, m].
    """

    mu: float
    state: str
    dominant_frequency_hz: float
    modes: list
    max_opening: float
    open_fraction: np.ndarray
    loudest: int
    rms_rotor_velocity: float
    sound_power_level_db: float
    envelope_time: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    envelope: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    spectrum_hz: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))
    spectrum: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0))

    @property
    def decays(self) -> bool:
        """The motion dies out."""
        return self.state == "decays"

    @property
    def limit_cycle(self) -> bool:
        """The motion saturates into a steady envelope with contact loss."""
        return self.state == "limit_cycle"

    def record(self) -> dict:
        """As JSON (``transient.json``)."""
        return {"mu": self.mu, "state": self.state, "decays": self.decays, "limit_cycle": self.limit_cycle,
                "dominant_frequency_hz": self.dominant_frequency_hz, "modes": self.modes,
                "max_opening_over_lift_off": self.max_opening,
                "open_fraction": {"mean": float(self.open_fraction.mean()), "max": float(self.open_fraction.max()),
                                  "elements_ever_open": int(np.count_nonzero(self.open_fraction))},
                "rms_rotor_velocity_m_s": self.rms_rotor_velocity,
                "sound_power_level_db_estimate": self.sound_power_level_db}


#: rho c of air at 20 C [Pa s/m].
AIR_IMPEDANCE = 413.0
#: Roots below this frequency [Hz] are not squeal (a growing real root is a divergence).
MIN_FREQUENCY_HZ = 1.0
#: The linear regime of a transient ends where an element's opening first reaches this share of
#: its lift-off opening (the growth rates are fitted before).
LINEAR_REGIME = 0.1
#: Envelope change over the last quarter below which the motion counts as saturated.
SATURATION_TOL = 0.05


def _envelope(x: np.ndarray, window: int) -> np.ndarray:
    """RMS over consecutive windows of ``window`` samples."""
    k = x.size // window
    return np.sqrt(np.mean(x[:k * window].reshape(k, window) ** 2, axis=-1))


def linear_roots(model: ContactModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues, right and left eigenvectors (columns) of the linearisation at q = 0."""
    lam, vl, vr = sla.eig(model.linear_first_order(), left=True, right=True)
    return lam, vr, vl


def summarise(model: ContactModel, run: Transient, window_periods: float = 10.0) -> TransientSummary:
    """The :class:`TransientSummary` of ``run`` on ``model`` (envelopes over windows of
    ``window_periods`` periods of the fastest unstable root)."""
    n = model.n
    t, y = run.time, run.states
    dt = float(t[1] - t[0])
    lam, vr, vl = linear_roots(model)
    unstable = np.flatnonzero((lam.real > 0) & (lam.imag > 2 * math.pi * MIN_FREQUENCY_HZ))
    g = model.rows[0] @ y[:n]
    rel = g / model.opening[:, None]
    tail = slice(int(0.75 * t.size), None)
    opened = rel > 1.0
    # the linear regime: until an element has closed LINEAR_REGIME of its lift-off opening
    beyond = np.abs(rel).max(axis=0) > LINEAR_REGIME
    linear_end = int(np.argmax(beyond)) if beyond.any() else t.size
    # the modal amplitude of root j, eta_j = w_j^H y / (w_j^H v_j): exact for the linear model
    amp = (vl[:, unstable].conj().T @ y) / np.einsum("ij,ij->j", vl[:, unstable].conj(), vr[:, unstable])[:, None]
    energy = np.mean(np.abs(amp[:, tail]) ** 2, axis=1) * np.abs(lam[unstable]) ** 2
    total = float(energy.sum())
    modes = []
    for i, j in enumerate(unstable):
        rate = math.nan
        if linear_end * dt > 2 * 2 * math.pi / lam[j].imag:  # two periods at least
            tt, a = t[:linear_end], np.log(np.maximum(np.abs(amp[i, :linear_end]), 1e-300))
            keep = tt >= 0.5 * tt[-1]
            rate = float(np.polyfit(tt[keep], a[keep], 1)[0])
        modes.append({"frequency_hz": float(lam[j].imag / (2 * math.pi)), "cea_growth_rate": float(lam[j].real),
                      "linear_growth_rate": rate, "energy_share": float(energy[i] / total) if total > 0 else 0.0})
    modes.sort(key=lambda m: -m["energy_share"])
    fastest = max([m["frequency_hz"] for m in modes], default=0.0)
    window = max(int(round(window_periods / (fastest * dt))) if fastest > 0 else t.size // 20, 4)
    env = _envelope(np.sqrt(np.mean(rel ** 2, axis=0)), window)
    last = env[int(0.75 * env.size):]
    trend = np.polyfit(np.arange(env.size), np.log(np.maximum(env, 1e-300)), 1)[0] if env.size >= 2 else 0.0
    # decays: its least-squares trend loses more than SATURATION_TOL over the run (a steady
    # envelope, sampled over windows that are no whole number of periods, wobbles either way)
    decays = bool(env.size >= 2 and env[-1] < env[0] and trend * (env.size - 1) < math.log(1 - SATURATION_TOL))
    limit = bool(not decays and last.size >= 2 and np.ptp(last) <= SATURATION_TOL * last.mean() and opened.any())
    third = env[int(0.5 * env.size):int(0.75 * env.size)]
    bounded = last.size >= 1 and third.size >= 1 and last.mean() < (1 + 4 * SATURATION_TOL) * third.mean()
    state = ("decays" if decays else "limit_cycle" if limit else
             "irregular" if opened.any() and bounded else "grows")
    loudest = int(np.argmax(np.abs(g[:, tail]).max(axis=1)))
    opening = g[loudest, tail]
    hann = np.hanning(opening.size)
    spec = 2.0 * np.abs(np.fft.rfft((opening - opening.mean()) * hann)) / hann.sum()
    freqs = np.fft.rfftfreq(opening.size, dt)
    dominant = float(freqs[int(np.argmax(spec[1:])) + 1]) if spec.size > 1 else math.nan
    v_rotor = model.rotor @ y[n:, tail]
    area = model.area
    mean_square = float(np.sum(area[:, None] * v_rotor ** 2) / (area.sum() * v_rotor.shape[1]))
    power = AIR_IMPEDANCE * float(area.sum()) * mean_square
    level = 10.0 * math.log10(power / 1e-12) if power > 0 else -math.inf
    return TransientSummary(run.mu, state, dominant, modes, float(rel[:, tail].max()),
                            opened[:, tail].mean(axis=1), loudest, math.sqrt(mean_square), level,
                            t[0] + (np.arange(env.size) + 0.5) * window * dt, env, freqs, spec)


def start_state(model: ContactModel, amplitude: float, seed: int = 0) -> np.ndarray:
    """The perturbation a transient starts from: a seeded random displacement of every modal
    coordinate (standard normal), scaled so that its largest element opening is ``amplitude``
    times that element's lift-off opening, at rest."""
    if not amplitude > 0:
        raise ValueError(f"amplitude = {amplitude!r}: must be > 0 (a share of the lift-off opening; < 1 starts "
                         "in the linear regime)")
    q = np.random.default_rng(seed).standard_normal(model.n)
    q *= amplitude / np.abs((model.rows[0] @ q) / model.opening).max()
    return np.concatenate([q, np.zeros(model.n)])


@dataclass(frozen=True)
class TransientJob:
    """One transient of a study: the model at its mu and how to run it."""

    model: ContactModel
    duration: float
    sample_rate: float
    amplitude: float
    seed: int
    rtol: float
    method: str
    step: float | None = None


def run_transient(job: TransientJob) -> tuple[Transient, TransientSummary]:
    """Integrate and summarise one :class:`TransientJob` (a module-level function: the process
    pool's job)."""
    run = integrate(job.model, start_state(job.model, job.amplitude, job.seed), job.duration, job.sample_rate,
                    rtol=job.rtol, method=job.method, step=job.step)
    return run, summarise(job.model, run)


def transient_study(reduction: Reduction, case: Case, mus, duration: float, sample_rate: float,
                    amplitude: float = 1e-3, seed: int = 0, rtol: float = 1e-5, method: str = "ETD4",
                    workers: int | None = None, step: float | None = None) -> list[tuple[Transient, TransientSummary]]:
    """Transients of the reduced brake at each friction value of ``mus``, one per core on the
    process pool (:func:`brakefe.parallel.map_jobs`), each from the same seeded perturbation.
    On one worker they run here one after the other with BLAS's threads (the contact rows'
    products, M x N per evaluation, gain from them; the pool's workers have one each)."""
    import os

    from brakefe.parallel import map_jobs

    jobs = [TransientJob(contact_model(reduction, case, float(mu)), duration, sample_rate, amplitude, seed, rtol,
                         method, step) for mu in mus]
    if min((os.cpu_count() or 1) if workers is None else workers, len(jobs)) <= 1:
        return [run_transient(job) for job in jobs]
    return map_jobs(run_transient, jobs, workers)
