"""Linearised quadrotor agents and their controllers (thesis Ch. 5, Appendix A, Sec. 7.4).

Model (hover linearisation, docs/quadrotor.md): state
rho = [r_x, r_x', r_y, r_y', r_z, r_z', roll, roll', pitch, pitch', yaw, yaw']
(Appendix A's order), inputs u = [total thrust deviation [N], roll force
difference [N], pitch force difference [N], yaw torque [N m]], outputs the
position r = [r_x, r_y, r_z]. The thesis gives m and g but not the matrices
or the inertias; the values below are our documented choice.

Design: a full-state LQR inner loop with the thesis' weights (Sec. 5.4), then
the formation controller K_FT by mixed-sensitivity H-infinity synthesis
(python-control ``mixsyn`` with slycot) with W_S = I_3 (x) 1/(s + 1e-4) and
W_K = I_4 (x) 50 (s + 1e3)/(s + 1e6), for the loop of one agent (the
decomposition of Sec. 5.2.2); the networked closed loop A_hat of eq. (5.11)
is then checked for the actual graph's normalised Laplacian.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import os
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import solve_continuous_are

from swarm_agent.core.dynamics import zero_order_hold

MASS = 0.64  # [kg], Appendix A
GRAVITY = 9.81  # [m/s^2], Appendix A
INERTIA_XX = 0.0075  # [kg m^2] roll, our choice (a 0.64 kg quadrotor of ~0.5 m span)
INERTIA_YY = 0.0075  # [kg m^2] pitch, our choice
INERTIA_ZZ = 0.013  # [kg m^2] yaw, our choice
ARM_LENGTH = 0.23  # [m] rotor to centre, our choice

# Sec. 5.4 weights.
LQR_R = np.diag([100.0, 0.1, 25.0, 25.0])
LQR_Q = np.diag([0.04, 1.0, 0.04, 1.0, 0.5, 20.0, 0.25, 1.0, 1e3, 50.0, 1e3, 50.0])
# Sec. 5.4 weighting filters: W_S = 1/(s + W_S_POLE), W_K = W_K_GAIN (s + W_K_ZERO)/(s + W_K_POLE).
W_S_POLE, W_K_GAIN, W_K_ZERO, W_K_POLE = 1e-4, 50.0, 1e3, 1e6
STATES, INPUTS, OUTPUTS = 12, 4, 3
CACHE_ENV = "SWARM_SEEK_CACHE"  # directory of the design cache (default: $XDG_CACHE_HOME/swarm-seek)


@dataclass(frozen=True)
class StateSpace:
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray


def hover_model() -> StateSpace:
    """A, B, C of the hover linearisation (Appendix A's states, our derivation).

    r_x'' = g pitch, r_y'' = -g roll (small-angle tilt of the thrust g m),
    r_z'' = u_1 / m, roll'' = l u_2 / I_xx, pitch'' = l u_3 / I_yy,
    yaw'' = u_4 / I_zz. Marginally stable (Assumption 3): every pole at 0.
    """
    a = np.zeros((STATES, STATES))
    for k in range(6):
        a[2 * k, 2 * k + 1] = 1.0
    a[1, 8] = GRAVITY
    a[3, 6] = -GRAVITY
    b = np.zeros((STATES, INPUTS))
    b[5, 0] = 1.0 / MASS
    b[7, 1] = ARM_LENGTH / INERTIA_XX
    b[9, 2] = ARM_LENGTH / INERTIA_YY
    b[11, 3] = 1.0 / INERTIA_ZZ
    c = np.zeros((OUTPUTS, STATES))
    c[0, 0] = c[1, 2] = c[2, 4] = 1.0
    return StateSpace(a, b, c, np.zeros((OUTPUTS, INPUTS)))


def lqr_gain(model: StateSpace, q: np.ndarray = LQR_Q, r: np.ndarray = LQR_R) -> np.ndarray:
    """K_L of the local loop zeta = -K_L x + u (Sec. 5.2.1), from the continuous Riccati equation."""
    p = solve_continuous_are(model.a, model.b, q, r)
    return np.linalg.solve(r, model.b.T @ p)


def locally_stabilised(model: StateSpace, k_l: np.ndarray) -> StateSpace:
    """Eq. (5.5): A = A_p - B_u K_L (Hurwitz), same B, C."""
    return StateSpace(model.a - model.b @ k_l, model.b, model.c, model.d)


@dataclass(frozen=True)
class FormationController:
    """K_FT of eq. (5.2): vdot = A_K v + B_K e, u = C_K v + D_K e."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    gamma: float  # achieved H-infinity norm of [W_S S; W_K K S]

    @property
    def order(self) -> int:
        return len(self.a)


def synthesise_formation_controller(plant: StateSpace) -> FormationController:
    """Mixed-sensitivity H-infinity design of K_FT for one locally stabilised agent (Secs. 5.2.1, 5.4)."""
    import control  # python-control (with slycot): imported here, only design needs it

    s = control.tf("s")
    w_s = control.append(*[control.ss(1 / (s + W_S_POLE))] * OUTPUTS)
    w_k = control.append(*[control.ss(W_K_GAIN * (s + W_K_ZERO) / (s + W_K_POLE))] * INPUTS)
    g = control.ss(plant.a, plant.b, plant.c, plant.d)
    with warnings.catch_warnings():  # python-control 0.10.2's mixsyn calls its own deprecated connect()
        warnings.filterwarnings("ignore", message="connect\\(\\) is deprecated", category=FutureWarning)
        k, _, info = control.mixsyn(g, w1=w_s, w2=w_k)
    return FormationController(np.asarray(k.A), np.asarray(k.B), np.asarray(k.C), np.asarray(k.D), float(info[0]))


def networked_closed_loop(plant: StateSpace, k: FormationController, normalised_laplacian: np.ndarray) -> np.ndarray:
    """A_hat = I_N (x) A_tilde + L_bar (x) F_tilde of eq. (5.11), with e_F normalised by |N_i| (eq. (5.3))."""
    n_k = k.order
    a_tilde = np.block([[plant.a, plant.b @ k.c], [np.zeros((n_k, STATES)), k.a]])
    f_tilde = np.block([[-plant.b @ k.d @ plant.c, np.zeros((STATES, n_k))], [-k.b @ plant.c, np.zeros((n_k, n_k))]])
    n = len(normalised_laplacian)
    return np.kron(np.eye(n), a_tilde) + np.kron(normalised_laplacian, f_tilde)


@dataclass(frozen=True)
class QuadrotorDesign:
    """The hover model, its LQR gain K_L and the formation controller K_FT (Secs. 5.2.1, 5.4)."""

    model: StateSpace
    k_l: np.ndarray  # (4, 12)
    controller: FormationController

    @property
    def locally_stabilised(self) -> StateSpace:
        return locally_stabilised(self.model, self.k_l)


def synthesise_thesis_design() -> QuadrotorDesign:
    """The Sec. 5.4 design: LQR with the thesis' weights, then K_FT (about 1.5 s).

    Deterministic: every process gets the same matrices bit for bit
    (tests/test_quadrotor.py checks it), which the ROS == batch equality needs.
    """
    model = hover_model()
    k_l = lqr_gain(model)
    return QuadrotorDesign(model, k_l, synthesise_formation_controller(locally_stabilised(model, k_l)))


def _design_cache_file() -> Path:
    """Cache file named by a digest of every input of the synthesis and the libraries that compute it."""
    model = hover_model()
    digest = hashlib.sha256()
    for array in (model.a, model.b, model.c, LQR_Q, LQR_R, np.array([W_S_POLE, W_K_GAIN, W_K_ZERO, W_K_POLE])):
        digest.update(np.ascontiguousarray(array, dtype=float).tobytes())
    for package in ("control", "slycot", "scipy", "numpy"):
        digest.update(f"{package}={importlib.metadata.version(package)};".encode())
    base = os.environ.get(CACHE_ENV) or Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "swarm-seek"
    return Path(base) / f"quadrotor-design-{digest.hexdigest()[:16]}.npz"


@functools.lru_cache(maxsize=1)
def thesis_design() -> QuadrotorDesign:
    """``synthesise_thesis_design()``, through a file cache shared by the processes of a run.

    A run starts about ten processes that each need the design; the first
    one to synthesise stores it (atomically), the others load the same bits.
    A missing, unreadable or unwritable cache only costs the synthesis.
    """
    path = _design_cache_file()
    try:
        with np.load(path) as f:
            k = FormationController(f["a"], f["b"], f["c"], f["d"], float(f["gamma"]))
            return QuadrotorDesign(hover_model(), f["k_l"], k)
    except (OSError, KeyError, ValueError):
        pass
    design = synthesise_thesis_design()
    k = design.controller
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path.parent, suffix=".npz", delete=False) as tmp:
            np.savez(tmp, a=k.a, b=k.b, c=k.c, d=k.d, gamma=k.gamma, k_l=design.k_l)
        os.replace(tmp.name, path)
    except OSError:
        pass
    return design


@dataclass(frozen=True)
class SampledController:
    """What an agent runs at control period T: LQR K_L plus K_FT discretised by a ZOH on e.

    v[k+1] = A_d v[k] + B_d e[k], u[k] = C_K v[k] + D_K e[k] - K_L x[k]
    (eqs. (5.2)/(7.17) with the local loop of Sec. 5.2.1; the thesis writes
    zeta = K_L x + u with K_L of the opposite sign).
    """

    a_d: np.ndarray  # (19, 19)
    b_d: np.ndarray  # (19, 3)
    c: np.ndarray  # (4, 19)
    d: np.ndarray  # (4, 3)
    k_l: np.ndarray  # (4, 12)

    @property
    def order(self) -> int:
        return len(self.a_d)


def sampled_controller(design: QuadrotorDesign, period: float) -> SampledController:
    """K_FT's exact zero-order-hold discretisation at ``period`` (its input e is held over a period)."""
    k = design.controller
    a_d, b_d = zero_order_hold(k.a, k.b, period)
    return SampledController(a_d, b_d, k.c, k.d, design.k_l)


def sampled_mode_radius(design: QuadrotorDesign, period: float, lam: complex) -> float:
    """Spectral radius of the sampled closed loop of one normalised-Laplacian mode lambda (eq. (5.7) sampled).

    Plant and K_FT both ZOH-sampled, e = -lambda r (the formation part), state [x, v].
    """
    p, ctl = design.model, sampled_controller(design, period)
    a_p, b_p = zero_order_hold(p.a, p.b, period)
    top = np.hstack([a_p - b_p @ ctl.k_l - lam * b_p @ ctl.d @ p.c, b_p @ ctl.c])
    bottom = np.hstack([-lam * ctl.b_d @ p.c, ctl.a_d])
    return float(np.max(np.abs(np.linalg.eigvals(np.vstack([top, bottom])))))


def lti_command(
    states: np.ndarray, controller_states: np.ndarray, errors: np.ndarray, ctl: SampledController, hold: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """One control step of eq. (5.2)/(7.17) with the LQR inner loop, for one agent or stacked agents.

    ``states`` (..., 12) the measured agent states (Appendix A order),
    ``controller_states`` (..., 19) v[k], ``errors`` (..., 3) e_F + e_T,
    ``hold`` (12,) the state the LQR loop regulates to (the thesis: 0; a
    position offset keeps the model's dynamics, A hold = 0).
    Returns (u (..., 4), v[k+1]).
    """
    u = controller_states @ ctl.c.T + errors @ ctl.d.T - (states - hold) @ ctl.k_l.T
    return u, controller_states @ ctl.a_d.T + errors @ ctl.b_d.T


def ramp_gain(design: QuadrotorDesign) -> float:
    """Speed of the formation per unit of a constant tracking input e_T [m/s per unit].

    In the consensus mode (lambda = 0) the agent is the open loop G K_FT; with
    W_S's near-integrator, K_FT integrates e_T and the position ramps at
    |s G(s) K(s)| for 1e-4 << s << the loop's bandwidth (evaluated at s = 0.01 j; x and y alike).
    """
    plant, k = design.locally_stabilised, design.controller
    s = 0.01j
    g = plant.c @ np.linalg.solve(s * np.eye(STATES) - plant.a, plant.b)
    kk = k.c @ np.linalg.solve(s * np.eye(k.order) - k.a, k.b) + k.d
    return float(abs((s * g @ kk)[0, 0]))


def state_vector(position: ArrayLike, velocity: ArrayLike, attitude: ArrayLike) -> np.ndarray:
    """Appendix A's state [r_x, r_x', r_y, r_y', r_z, r_z', roll, roll', pitch, pitch', yaw, yaw'].

    ``position``/``velocity`` (..., 3), ``attitude`` (..., 6) = [roll, roll', pitch, pitch', yaw, yaw'].
    """
    position, velocity = np.asarray(position, float), np.asarray(velocity, float)
    pv = np.stack([position, velocity], axis=-1).reshape(*position.shape[:-1], 6)
    return np.concatenate([pv, np.asarray(attitude, float)], axis=-1)
