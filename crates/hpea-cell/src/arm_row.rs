//! A trajectory row judged by the whole-arm model (issue 23): the [`crate::arm`] contact at
//! the sample, its impact at the programmed speed, its speed scale from the same model's
//! search, the static clamp bound and the Annex A figures beside a free contact.

use hpea_impact::Actuator;
use hpea_iso15066::Outcome;
use hpea_robot::Trajectory;
use hpea_sweep::{ContactPoint, PointResult, SpeedSearch};

use crate::check::{every_lower_speed_passes, slower_approach_fails, ActuatorInertia};
use crate::{Check, Contact, Row};

impl Check<'_> {
    /// A contact judged by the whole-arm model (issue 23, [`crate::arm`]): the impact at the
    /// programmed speed, the speed scale from the same model's speed search (every slower
    /// evaluated speed passes), the static clamp bound of a clamped contact, the force left
    /// on the body, and the Annex A two-body figures beside a free contact's verdict.
    pub(crate) fn whole_arm_row(
        &self,
        trajectory: &Trajectory,
        c: &Contact,
        qdot: &[Vec<f64>],
    ) -> Row {
        let mut row = self.empty_row(trajectory, c, Actuator::Electric);
        row.model = "whole-arm";
        if let Err(msg) = self.fill_whole_arm_row(trajectory, c, qdot, &mut row) {
            row.verdict = Outcome::Error;
            row.note = format!("not evaluated: {msg}");
        }
        row
    }

    fn fill_whole_arm_row(
        &self,
        trajectory: &Trajectory,
        c: &Contact,
        qdot: &[Vec<f64>],
        row: &mut Row,
    ) -> Result<(), String> {
        // A contact without numbers (a cast that did not converge, a point no joint moves)
        // carries its reason here.
        c.reflected_mass_kg.as_ref().map_err(|e| e.clone())?;
        let k = c.sample;
        let config = self
            .robot
            .configuration(&trajectory.q[k], &qdot[k])
            .map_err(|e| e.to_string())?;
        let region = &self.cell.regions[c.region].params;
        let data = self.limits.region(region.region);
        let part_cover = self
            .cell
            .parts
            .iter()
            .find(|p| p.link == c.link)
            .map(|p| p.cover.stiffness_n_per_m);
        let mut cp = self.base.contact.clone();
        cp.body_stiffness_n_per_m = data.spring_constant_n_per_m;
        if let Some(part) = self.cell.parts.iter().find(|p| p.link == c.link) {
            // The link's cover: its stiffness, and its thickness, at which it bottoms out.
            cp.cover_stiffness_n_per_m = part.cover.stiffness_n_per_m;
            cp.cover_thickness_m = Some(part.cover.thickness_m);
        }
        cp.body_mass_kg = (!region.constrained).then_some(data.effective_mass_kg);
        let contact = cp.model();
        let body = if region.constrained {
            hpea_arm::BodySupport::Clamped
        } else {
            hpea_arm::BodySupport::Free {
                effective_mass_kg: data.effective_mass_kg,
            }
        };
        let free: Vec<String> = self.robot.free_joints().map(|j| j.name.clone()).collect();
        let decel: Vec<f64> = (0..free.len())
            .map(|i| self.stop.deceleration_rad_per_s2(i, &free, qdot[k][i]))
            .collect();
        let driving = free.iter().position(|n| *n == c.driving_joint);
        let stop = self.stop.impact_stop(
            self.base.stop.as_ref(),
            driving.map_or(decel[0], |d| decel[d]),
        );
        let stated = |j: &str| {
            self.robot
                .joints
                .iter()
                .any(|x| x.name == j && x.armature > 0.0)
        };
        let inputs = crate::arm::Inputs {
            robot: self.robot,
            base: &self.base,
            whole_arm: &self.whole_arm,
            add_actuator_inertia: self.actuator_inertia == ActuatorInertia::Added,
            stated_armature: &stated,
        };
        let (arm, clamp) = crate::arm::build(
            &inputs,
            &config,
            c.link,
            &c.point_link_m,
            &c.normal,
            &qdot[k],
            &decel,
            body,
            contact,
        )?;
        let sim = crate::arm::simulation(&self.base, stop.clone());
        let v0 = c.approach_speed_m_per_s;
        let point = ContactPoint {
            label: region.name.clone(),
            contact_distance_m: c.lever_arm_m,
            body_region: region.region,
            constrained: region.constrained,
            surface: self.link_surfaces[c.link],
            cover_stiffness_n_per_m: part_cover,
            cover_thickness_m: cp.cover_thickness_m,
        };
        let judge = |v: f64| -> (PointResult, Option<hpea_arm::ArmImpactResult>) {
            let mut pr =
                PointResult::unassessed(&self.limits, &point, 0, Actuator::Electric, v, 0.0);
            match hpea_arm::simulate(&arm.with_speed_scale(v / v0), &sim) {
                Ok(r) => {
                    pr.observed_s = Some(r.observed_s);
                    hpea_sweep::assess_observed(
                        &self.limits,
                        &point,
                        self.pressure_measure,
                        &r.observed_contact(),
                        r.peak_force_n,
                        &mut pr,
                    );
                    (pr, Some(r))
                }
                Err(e) => {
                    pr.note = e.to_string();
                    (pr, None)
                }
            }
        };
        let (pr, run) = judge(v0);
        let run = run.ok_or_else(|| pr.note.clone())?;
        row.peak_force_n = pr.peak_force_n;
        row.limit_n = pr.limit_n;
        row.peak_pressure_pa = pr.peak_pressure_pa;
        row.pressure_limit_pa = pr.pressure_limit_pa;
        row.verdict = pr.verdict;
        row.detector = stop.detector();
        row.detection_time_s = run.detection_time_s;
        row.stop_category = stop.category.map(u8::from);
        row.stop_deceleration_rad_per_s2 = Some(stop.deceleration_rad_per_s2);
        row.force_left_n = run.settled.then_some(run.final_force_n);
        let mut notes: Vec<String> = Vec::new();
        if !pr.note.is_empty() {
            notes.push(pr.note.clone());
        }
        if region.constrained {
            row.static_clamp_force_n = clamp.force_n;
            match (clamp.force_n, clamp.limiting_joint) {
                (Some(f), j) => notes.push(format!(
                    "static clamp bound {f:.1} N{}",
                    j.map(|j| format!(" (limited by `{}`)", free[j]))
                        .unwrap_or_default()
                )),
                (None, _) => notes.push(clamp.note.clone().unwrap_or_default()),
            }
        }
        if !run.saturated_joints.is_empty() {
            notes.push(format!(
                "at the torque limit: {}",
                run.saturated_joints.join(", ")
            ));
        }
        // The standard's figures beside a free contact (never the verdict), with the arm's
        // own mass along the normal (Khatib 1995 on the model's `M`, actuators included).
        let m_arm = arm
            .mass_matrix_kg_m2
            .clone()
            .cholesky()
            .map(|f| 1.0 / arm.normal_jacobian_m.dot(&f.solve(&arm.normal_jacobian_m)));
        if let Some(m_u) = &m_arm {
            let mu = hpea_iso15066::annex_a::reduced_mass_kg(data.effective_mass_kg, *m_u);
            if let (false, Ok(mu)) = (region.constrained, mu) {
                let f2 = contact.two_body_peak_force_n(mu, v0);
                row.two_body_force_n = Some(f2);
                row.annex_a_max_speed_m_per_s = row.limit_n.and_then(|l| {
                    hpea_iso15066::annex_a::max_permissible_speed_from_force_m_per_s(
                        l,
                        mu,
                        data.spring_constant_n_per_m,
                    )
                    .ok()
                });
            }
        }
        // The speed scale: the same model's search over the approach speed.
        let search = SpeedSearch {
            scan_points: self.whole_arm.scan_points,
            ..self.search
        };
        match hpea_sweep::largest_passing_speed(|v| judge(v).0, &search) {
            Ok(res) => {
                row.max_speed_m_per_s = res.largest_passing;
                row.speed_scale = res.largest_passing.map(|m| m / v0);
                if !res.converged && !res.note.is_empty() {
                    notes.push(format!("speed scale: {}", res.note));
                }
                let checked = every_lower_speed_passes(row.verdict, row.speed_scale);
                if checked != row.verdict {
                    row.verdict = checked;
                    notes.push(slower_approach_fails(
                        v0,
                        res.lowest_non_pass
                            .as_ref()
                            .map(|s| (s.evaluation.verdict.to_string(), s.speed)),
                    ));
                }
            }
            Err(e) => {
                if row.verdict == Outcome::Pass {
                    row.verdict = Outcome::Inconclusive;
                }
                notes.push(format!("no speed scale: {e}"));
            }
        }
        row.note = notes.join("; ");
        Ok(())
    }
}
