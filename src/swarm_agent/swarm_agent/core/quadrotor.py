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

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.linalg import solve_continuous_are

MASS = 0.64  # [kg], Appendix A
GRAVITY = 9.81  # [m/s^2], Appendix A
INERTIA_XX = 0.0075  # [kg m^2] roll, our choice (a 0.64 kg quadrotor of ~0.5 m span)
INERTIA_YY = 0.0075  # [kg m^2] pitch, our choice
INERTIA_ZZ = 0.013  # [kg m^2] yaw, our choice
ARM_LENGTH = 0.23  # [m] rotor to centre, our choice

# Sec. 5.4 weights.
LQR_R = np.diag([100.0, 0.1, 25.0, 25.0])
LQR_Q = np.diag([0.04, 1.0, 0.04, 1.0, 0.5, 20.0, 0.25, 1.0, 1e3, 50.0, 1e3, 50.0])
STATES, INPUTS, OUTPUTS = 12, 4, 3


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
    w_s = control.append(*[control.ss(1 / (s + 1e-4))] * OUTPUTS)
    w_k = control.append(*[control.ss(50 * (s + 1e3) / (s + 1e6))] * INPUTS)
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
