//! The static clamp bound: the largest force the whole arm can press along the contact
//! normal at rest with every drive within its torque limit, gravity included (the torque
//! box; `shared/reference/whole-arm-contact.md`).
//!
//! At rest the joint torques balance gravity and the contact: `tau = g(q) + a f - T^T f_t`
//! (`a = J^T n`, `T` the tangent rows of `J`, `f` the force along the normal, `f_t` the
//! friction across it). The bound is the linear programme
//!
//! ```text
//! maximise f   subject to   -tau_max <= g + a f - T^T f_t <= tau_max,   |f_t| <= mu f,   f >= 0
//! ```
//!
//! For `mu = 0` it is one-dimensional: `f_max = min over a_i != 0 of (tau_max,i - sign(a_i) g_i) / |a_i|`
//! (and the arm must hold itself: `|g_i| <= tau_max,i` where `a_i = 0`). For `mu > 0` the
//! friction disc is replaced by the regular polygon of [`FRICTION_POLYGON_SIDES`] sides
//! *around* it (which contains the disc), so the bound can only be larger than the true
//! one: conservative, by at most the factor `1/cos(pi/K)` on the friction's share. The
//! programme has three unknowns and is solved exactly by enumerating the vertices of its
//! feasible polytope.

use serde::Serialize;

/// Sides of the polygon around the friction disc.
pub const FRICTION_POLYGON_SIDES: usize = 16;

/// The static clamp bound of a contact.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticClamp {
    /// The largest static force along the normal, N (None: the arm cannot hold itself
    /// against gravity within its limits at this pose, or press at all).
    pub force_n: Option<f64>,
    /// The joint whose limit bounds it (the first at its limit at the optimum).
    pub limiting_joint: Option<usize>,
    /// Why there is no bound, when there is none.
    pub note: Option<String>,
}

/// The static clamp bound for levers `a = J^T n` (m/rad), tangent levers `t` (m/rad),
/// gravity torques `g` (N m), torque limits (N m) and friction coefficient `mu` (module
/// docs). All slices have one entry per joint.
pub fn static_clamp_force(
    a: &[f64],
    t: [&[f64]; 2],
    g: &[f64],
    tau_max: &[f64],
    mu: f64,
) -> StaticClamp {
    let n = a.len();
    // Constraints `c . x <= b` over x = (f, f_t1, f_t2).
    let mut rows: Vec<([f64; 3], f64, Option<usize>)> = Vec::with_capacity(2 * n + 20);
    for i in 0..n {
        // tau_i = g_i + a_i f - t1_i ft1 - t2_i ft2
        let c = [a[i], -t[0][i], -t[1][i]];
        rows.push((c, tau_max[i] - g[i], Some(i)));
        rows.push(([-c[0], -c[1], -c[2]], tau_max[i] + g[i], Some(i)));
    }
    rows.push(([-1.0, 0.0, 0.0], 0.0, None));
    if mu > 0.0 {
        // The circumscribed polygon: for each side direction u_k, u_k . f_t <= mu f.
        let k = FRICTION_POLYGON_SIDES;
        for j in 0..k {
            let th = 2.0 * std::f64::consts::PI * j as f64 / k as f64;
            rows.push(([-mu, th.cos(), th.sin()], 0.0, None));
        }
    } else {
        rows.push(([0.0, 1.0, 0.0], 0.0, None));
        rows.push(([0.0, -1.0, 0.0], 0.0, None));
        rows.push(([0.0, 0.0, 1.0], 0.0, None));
        rows.push(([0.0, 0.0, -1.0], 0.0, None));
    }
    let scale: f64 = 1.0 + tau_max.iter().fold(0.0f64, |m, &x| m.max(x));
    let feasible = |x: &[f64; 3]| {
        rows.iter()
            .all(|(c, b, _)| c[0] * x[0] + c[1] * x[1] + c[2] * x[2] <= b + 1e-9 * scale)
    };
    let mut best: Option<([f64; 3], f64)> = None;
    let r = rows.len();
    for i in 0..r {
        for j in i + 1..r {
            for k in j + 1..r {
                let m = nalgebra::Matrix3::from_rows(&[
                    nalgebra::RowVector3::from(rows[i].0),
                    nalgebra::RowVector3::from(rows[j].0),
                    nalgebra::RowVector3::from(rows[k].0),
                ]);
                let Some(inv) = m.try_inverse() else { continue };
                let x = inv * nalgebra::Vector3::new(rows[i].1, rows[j].1, rows[k].1);
                let x = [x[0], x[1], x[2]];
                if !x.iter().all(|v| v.is_finite()) || !feasible(&x) {
                    continue;
                }
                if best.is_none_or(|(_, f)| x[0] > f) {
                    best = Some((x, x[0]));
                }
            }
        }
    }
    match best {
        None => StaticClamp {
            force_n: None,
            limiting_joint: None,
            note: Some(
                "no static equilibrium within the joint limits: the arm cannot hold itself against gravity at this pose".into(),
            ),
        },
        Some((x, f)) => {
            // The limiting joint: the one whose upper or lower torque bound is tight.
            let limiting = rows
                .iter()
                .filter(|(_, _, j)| j.is_some())
                .find(|(c, b, _)| (c[0] * x[0] + c[1] * x[1] + c[2] * x[2] - b).abs() <= 1e-7 * scale)
                .and_then(|(_, _, j)| *j);
            StaticClamp {
                force_n: Some(f.max(0.0)),
                limiting_joint: limiting,
                note: None,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `mu = 0`: the closed form of the module docs, computed here independently.
    #[test]
    fn frictionless_is_the_closed_form() {
        let a = [0.0, 0.42, -0.31, 0.09, 0.0, 0.02];
        let g = [0.0, -43.7, -18.72, -2.8, 0.0, 0.0];
        let lim = [150.0, 150.0, 150.0, 28.0, 28.0, 28.0];
        let z = [0.0; 6];
        let got = static_clamp_force(&a, [&z, &z], &g, &lim, 0.0);
        let mut want = f64::INFINITY;
        for i in 0..6 {
            if a[i] != 0.0 {
                want = want.min((lim[i] - a[i].signum() * g[i]) / a[i].abs());
            }
        }
        let f = got.force_n.unwrap();
        assert!((f - want).abs() <= 1e-9 * want, "{f} vs {want}");
    }

    /// Friction across the normal can only raise the bound, and the polygon around the disc
    /// gives at least what the disc gives (checked against a dense sampling of the disc).
    #[test]
    fn friction_raises_the_bound_and_the_polygon_bounds_the_disc() {
        let a = [0.3, 0.2];
        let t1 = [0.0, 0.25];
        let t2 = [0.0, 0.0];
        let g = [5.0, -3.0];
        let lim = [30.0, 10.0];
        let f0 = static_clamp_force(&a, [&t1, &t2], &g, &lim, 0.0)
            .force_n
            .unwrap();
        let f1 = static_clamp_force(&a, [&t1, &t2], &g, &lim, 0.5)
            .force_n
            .unwrap();
        assert!(f1 > f0, "{f1} <= {f0}");
        // Dense search over (f, ft1) with |ft1| <= mu f for the disc's optimum.
        let mut best: f64 = 0.0;
        for k in 0..=4000 {
            let f = k as f64 * 0.05;
            for j in -200..=200 {
                let ft = 0.5 * f * j as f64 / 200.0;
                let ok = (0..2).all(|i| (g[i] + a[i] * f - t1[i] * ft).abs() <= lim[i]);
                if ok {
                    best = best.max(f);
                }
            }
        }
        assert!(f1 >= best - 0.05, "polygon {f1} below the disc's {best}");
        assert!(
            f1 <= best * 1.03 + 0.05,
            "polygon {f1} far above the disc's {best}"
        );
    }

    /// An arm that cannot hold itself has no bound, and says so.
    #[test]
    fn an_arm_that_cannot_hold_itself_has_no_bound() {
        let got = static_clamp_force(
            &[0.0, 0.5],
            [&[0.0; 2], &[0.0; 2]],
            &[200.0, 0.0],
            &[150.0, 150.0],
            0.0,
        );
        assert_eq!(got.force_n, None);
        assert!(got.note.unwrap().contains("cannot hold itself"));
    }
}
