#!/usr/bin/python3
"""Cutoff scan of docs/controller.md section 8: one horizontal axis (x, paper vehicle), linearised
about hover, sampled at 100 Hz with the zero-order hold; raw differences or the filtered
derivative at cutoff wf (zeta 1). Prints the largest closed-loop |z|, the phase and gain margins
(loop broken at the rotor-speed command) and the RMS per-update change of the command when the
disturbance acceleration is a slow Ornstein-Uhlenbeck process (tau 16 s, the Dryden u component
at 1 m and ~1.4 m/s), relative to raw. The C++ test SampledLoop.* computes the same margins.
"""
import numpy as np
from scipy.linalg import expm, solve_discrete_lyapunov

T, PM_MOTOR, K_X, G, TAU_D = 0.01, 389.7, 0.7619, 9.81, 16.0


def gains(k, poles=(-3.0, -4.0, -5.0)):
    a = np.poly(poles)  # s^3 + a2 s^2 + a1 s + a0
    return a[3] / k, a[2] / k, a[1] / k  # Kp, Kd, Kdd


def filter_foh(wf, zeta):
    A = np.array([[0.0, 1.0], [-wf**2, -2 * zeta * wf]])
    M = np.zeros((4, 4))
    M[:2, :2] = A
    M[1, 2] = wf**2
    M[2, 3] = 1 / T
    E = expm(M * T)
    return E[:2, :2], E[:2, 2], E[:2, 3]


def analyse(derivative, wf=50.0, zeta=1.0, k=K_X):
    Kp, Kd, Kdd = gains(k)
    # plant [V, A, J, w, d]: V' = A + d, A' = J, J' = k w, w' = pm (u - w), d' = -d/tau + noise
    Mc = np.zeros((5, 5))
    Mc[0, 1] = Mc[0, 4] = Mc[1, 2] = 1.0
    Mc[2, 3] = k
    Mc[3, 3] = -PM_MOTOR
    Mc[4, 4] = -1 / TAU_D
    M = np.zeros((6, 6))
    M[:5, :5] = Mc
    M[3, 5] = PM_MOTOR
    E = expm(M * T)
    Phi, Gam = E[:5, :5], E[:5, 5]
    VL = np.zeros((10, 10))
    VL[:5, :5] = -Mc
    VL[4, 9] = 1.0
    VL[5:, 5:] = Mc.T
    F = expm(VL * T)
    Qd = F[5:, 5:].T @ F[:5, 5:]
    if derivative == "raw":  # controller state [V_{n-1}, V_{n-2}]
        Ac = np.array([[0.0, 0.0], [1.0, 0.0]])
        Bc = np.array([1.0, 0.0])
        cV = -(Kp + Kd / T + Kdd / T**2)
        cx = np.array([Kd / T + 2 * Kdd / T**2, -Kdd / T**2])
    else:  # controller state [f, f', V_{n-1}]
        P2, g0, g1 = filter_foh(wf, zeta)
        P = np.column_stack([P2, g0 - g1])
        cf = np.array([-Kdd * wf**2, Kd - 2 * zeta * wf * Kdd])
        Ac = np.zeros((3, 3))
        Ac[:2] = P
        Bc = np.array([g1[0], g1[1], 1.0])
        cx = -(cf @ P)
        cV = -(Kp + Kdd * wf**2 + cf @ g1)
    nc = len(Bc)
    N = 5 + nc
    Aol = np.zeros((N, N))
    Aol[:5, :5] = Phi
    Aol[5:, 5:] = Ac
    Aol[5:, 0] += Bc
    Ku = np.zeros(N)
    Ku[0] = cV
    Ku[5:] = cx
    Bol = np.zeros(N)
    Bol[:5] = Gam
    A = Aol + np.outer(Bol, Ku)
    rho = max(abs(np.linalg.eigvals(A)[np.abs(np.linalg.eigvals(A) - np.exp(-T / TAU_D)) > 1e-9]))
    Qc = np.zeros((N, N))
    Qc[:5, :5] = Qd
    Pcov = solve_discrete_lyapunov(A, Qc)
    D = A - np.eye(N)
    du = np.sqrt(Ku @ D @ Pcov @ D.T @ Ku + Ku @ Qc @ Ku)
    ws = np.logspace(-2, np.log10(np.pi / T * 0.9999), 20000)
    L = np.array([-(Ku @ np.linalg.solve(np.exp(1j * w * T) * np.eye(N) - Aol, Bol)) for w in ws])
    mag, ph = np.abs(L), np.angle(L, deg=True)
    pm = min(((180 + ph[i]) % 360 if (180 + ph[i]) % 360 <= 180 else (180 + ph[i]) % 360 - 360)
             for i in np.where(np.diff(np.sign(mag - 1)))[0])
    gm = [-20 * np.log10(mag[i]) for i in np.where(np.diff(np.sign(L.imag)))[0] if L.real[i] < 0]
    return rho, pm, min([g for g in gm if g > 0], default=np.inf), du


if __name__ == "__main__":
    base = analyse("raw")[3]
    print("| derivative | max closed-loop abs(z) | phase margin [deg] | gain margin [dB] |"
          " command change per update (rel. to raw) |")
    print("|---|---|---|---|---|")
    rows = [("raw", {})] + [(f"filtered, wf = {w:g}", {"wf": w}) for w in (30, 40, 50, 60, 80)]
    for name, kw in rows:
        rho, pm, gm, du = analyse("raw" if name == "raw" else "filtered", **kw)
        print(f"| {name} | {rho:.4f} | {pm:.1f} | {gm:.1f} | {100 * du / base:.0f} % |")
