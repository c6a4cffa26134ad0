"""Analytic rigid-body models the classical controllers use (batched, closed form).

Both pendulum platforms as point masses, written from docs/sources.md#single-pendulum, #double-pendulum (not read
from MuJoCo; tests check them against MuJoCo's mass matrix and bias forces). Equations of motion
``M(q) qdd + h(q, qd) = tau`` in joint coordinates, h = Coriolis + gravity + damping.

Ankle prototype (pitch theta about +y, then roll phi about +x; point mass m at l):
tip = l (sin th cos ph, -sin ph, cos th cos ph); M = m l^2 diag(cos^2 ph, 1);
V = m g l cos th cos ph; h = [-2 m l^2 cos ph sin ph thd phd - m g l sin th cos ph + c thd,
m l^2 cos ph sin ph thd^2 - m g l cos th sin ph + c phd], c = k l^2.

Double pendulum (relative joints q = [ankle, hip], absolute theta = T q, T = [[1,0],[1,1]]):
M_abs = [[(m1+m2) l1^2, m2 l1 l2 cos(t1-t2)], [., m2 l2^2]],
h_abs = [m2 l1 l2 sin(t1-t2) t2d^2 - (m1+m2) g l1 sin t1, -m2 l1 l2 sin(t1-t2) t1d^2 - m2 g l2 sin t2];
in joint coordinates M = T^T M_abs T, h = T^T h_abs + k qd (T^T maps generalized forces on
theta to joint torques: tau_ankle = u1 + u2, tau_hip = u2, docs/sources.md#double-pendulum).
"""

from __future__ import annotations

import numpy as np

T_ABS = np.array([[1.0, 0.0], [1.0, 1.0]])


def ankle_dynamics(q: np.ndarray, qd: np.ndarray, mass: float, length: float, gravity: float,
                   damping: float) -> tuple[np.ndarray, np.ndarray]:
    """M (N, 2, 2) and h (N, 2) of the ankle prototype's point-mass pendulum."""
    th, ph = q[:, 0], q[:, 1]
    thd, phd = qd[:, 0], qd[:, 1]
    ml2 = mass * length ** 2
    mgl = mass * gravity * length
    cph, sph, cth, sth = np.cos(ph), np.sin(ph), np.cos(th), np.sin(th)
    n = q.shape[0]
    m = np.zeros((n, 2, 2))
    m[:, 0, 0] = ml2 * cph ** 2
    m[:, 1, 1] = ml2
    h = np.empty((n, 2))
    h[:, 0] = -2.0 * ml2 * cph * sph * thd * phd - mgl * sth * cph + damping * thd
    h[:, 1] = ml2 * cph * sph * thd ** 2 - mgl * cth * sph + damping * phd
    return m, h


def dip_dynamics(q: np.ndarray, qd: np.ndarray, m1: float, l1: float, m2: float, l2: float,
                 gravity: float, damping: float) -> tuple[np.ndarray, np.ndarray]:
    """M (N, 2, 2) and h (N, 2) of the double pendulum in joint coordinates."""
    th = q @ T_ABS.T
    thd = qd @ T_ABS.T
    d = th[:, 0] - th[:, 1]
    c12 = m2 * l1 * l2 * np.cos(d)
    s12 = m2 * l1 * l2 * np.sin(d)
    n = q.shape[0]
    m_abs = np.empty((n, 2, 2))
    m_abs[:, 0, 0] = (m1 + m2) * l1 ** 2
    m_abs[:, 0, 1] = m_abs[:, 1, 0] = c12
    m_abs[:, 1, 1] = m2 * l2 ** 2
    h_abs = np.empty((n, 2))
    h_abs[:, 0] = s12 * thd[:, 1] ** 2 - (m1 + m2) * gravity * l1 * np.sin(th[:, 0])
    h_abs[:, 1] = -s12 * thd[:, 0] ** 2 - m2 * gravity * l2 * np.sin(th[:, 1])
    m = T_ABS.T @ m_abs @ T_ABS
    h = h_abs @ T_ABS + damping * qd
    return m, h


def sip_linearization(mass: float, length: float, gravity: float, damping: float) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of one plane of the inverted pendulum, x = [theta, thetadot], u = torque
    (docs/sources.md#single-pendulum): xdot2 = (g/l) x1 - (k/m) x2 + T/(m l^2), with damping = k l^2."""
    ml2 = mass * length ** 2
    a = np.array([[0.0, 1.0], [gravity / length, -damping / ml2]])
    b = np.array([[0.0], [1.0 / ml2]])
    return a, b
