"""The electric lumped impact (Rouzbeh et al. 2019, section VII) written the way a Python
user would write a sweep of it: numpy arrays over the sweep points, one vectorised update
per time step. A speed peer for `hpea_impact::simulate_batch`, not a reference: it is not
part of `cargo test` and its numbers validate nothing.

Same equations as `crates/hpea-impact` (electric actuator, constrained head, paper
parameters of Tables 1-2, no payload, zero initial error, fixed observation window):

* contact-point reduction (eq. 30, eqs. 33-35): M = (I_act + I_link) / d^2,
  omega_n = 2 pi f_bw / (zeta + sqrt(1 + zeta^2)), K_P = M omega_n^2,
  K_D = 2 zeta sqrt(K_P M), F_max = tau_max / d, friction f_k = tau_k/d, f_s = tau_s/d,
  k_v = c_v/d^2;
* controller (eq. 32) sampled every T_s = 1 ms and held: F_e = clip(-K_P e - K_D e');
* Karnopp friction (eq. 31) with the zero-velocity band; contact F_i = K_hc max(x, 0)
  (eqs. 40-41);
* velocity Verlet at dt = 10 us with the half-step velocity and the predicted velocity in
  the friction law, exactly as `hpea_impact::sim`;
* bookkeeping per step: the peak force and its time.

Usage: python electric_sweep.py [--points-per-axis 316] [--window-s 0.03]
Prints `numpy_ns_per_point_step <x>` and the mean peak force (a sanity figure).
"""

import argparse
import time

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--points-per-axis", type=int, default=316)
    ap.add_argument("--window-s", type=float, default=0.03)
    ap.add_argument("--repeat", type=int, default=1)
    a = ap.parse_args()

    n_axis = a.points_per_axis
    speeds = np.linspace(0.05, 1.0, n_axis)
    dists = np.linspace(0.3, 0.9, n_axis)
    d, v0 = np.meshgrid(dists, speeds, indexing="ij")
    d = d.ravel()
    v0 = v0.ravel()
    n = d.size

    # Paper parameters (Tables 1-2).
    i_act, i_link = 0.90, 0.068
    f_bw, zeta = 19.4, 0.7
    tau_max = 39.5
    tau_k, tau_s, c_v = 3.43, 3.43, 0.3381
    k_h, k_c = 150e3, 25e3
    k_hc = k_h * k_c / (k_h + k_c)
    band = 1e-3
    dt, t_s = 1e-5, 1e-3
    steps_per_sample = int(round(t_s / dt))
    n_steps = int(np.ceil(a.window_s / dt - 1e-9))

    m = (i_act + i_link) / d**2
    wn = 2.0 * np.pi * f_bw / (zeta + np.sqrt(1.0 + zeta**2))
    kp = m * wn**2
    kd = 2.0 * zeta * np.sqrt(kp * m)
    f_lim = tau_max / d
    f_k, f_s, k_v = tau_k / d, tau_s / d, c_v / d**2
    inv_m = 1.0 / m
    half_dt = 0.5 * dt

    def friction(v, f_drive):
        slip = np.abs(v) > band
        stick = np.abs(f_drive) < f_s
        return np.where(
            slip,
            np.copysign(f_k, v) + k_v * v,
            np.where(stick, f_drive, np.copysign(f_s, f_drive)),
        )

    def accel(x, v, f_e):
        f_i = k_hc * np.maximum(x, 0.0)
        f_f = friction(v, f_e - f_i)
        return (f_e - f_f - f_i) * inv_m, f_i

    best = None
    best_cpu = None
    for _ in range(a.repeat):
        x = np.zeros(n)
        v = v0.copy()
        f_e = np.zeros(n)
        acc, f_i = accel(x, v, f_e)
        peak = np.zeros(n)
        t_peak = np.zeros(n)
        start = time.perf_counter()
        cpu_start = time.process_time()
        for step in range(n_steps):
            t = step * dt
            if step % steps_per_sample == 0:
                e = x - v0 * t
                de = v - v0
                f_e = np.clip(-kp * e - kd * de, -f_lim, f_lim)
                acc, f_i = accel(x, v, f_e)
            vh = v + acc * half_dt
            x = x + vh * dt
            v_pred = vh + acc * half_dt
            acc, f_i = accel(x, v_pred, f_e)
            v = vh + acc * half_dt
            up = f_i > peak
            peak = np.where(up, f_i, peak)
            t_peak = np.where(up, t + dt, t_peak)
        elapsed = time.perf_counter() - start
        cpu = time.process_time() - cpu_start
        best_cpu = cpu if best_cpu is None else min(best_cpu, cpu)
        best = elapsed if best is None else min(best, elapsed)
    print(f"points {n} steps {n_steps}")
    print(f"numpy_ns_per_point_step {best / (n * n_steps) * 1e9:.3f}")
    # Processor time of the process: not inflated by other jobs sharing the core.
    print(f"numpy_on_cpu_ns_per_point_step {best_cpu / (n * n_steps) * 1e9:.3f}")
    print(f"mean_peak_force_n {peak.mean():.3f}")


if __name__ == "__main__":
    main()
