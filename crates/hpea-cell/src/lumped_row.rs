//! A trajectory row judged on the driving joint alone (the pneumatic and hybrid actuators,
//! which have no whole-arm drive model): the lumped impact model of `hpea-impact` through
//! `hpea-sweep`'s one-point sweep, the two-body closed form for a free region, and the rule
//! that such a row is never a PASS.

use hpea_impact::Actuator;
use hpea_iso15066::{ContactType, Outcome};
use hpea_robot::Trajectory;
use hpea_sweep::{ContactPoint, MaxSpeed, SweepSpec};

use crate::check::{every_lower_speed_passes, slower_approach_fails, ActuatorInertia, Evaluated};
use crate::{Check, Contact, Row};

impl Check<'_> {
    /// The one-point sweep of a contact for an actuator (None with the reason when the
    /// contact cannot be mapped onto the impact model). Its stop is the robot's
    /// ([`crate::StopParams::impact_stop`]): the category, the reaction time and the
    /// deceleration of the driving joint at its speed in `qdot` (the joint velocities of
    /// every sample).
    pub(crate) fn spec(
        &self,
        c: &Contact,
        actuator: Actuator,
        qdot: &[Vec<f64>],
    ) -> Result<SweepSpec, String> {
        let m_u = c.reflected_mass_kg.clone()?;
        if let Some(p) = &c.driving_problem {
            return Err(p.clone());
        }
        // The sweep's speed range ends at 10 m/s: a row is never given a force computed at
        // another speed than its own (issue 24 item 2).
        if c.approach_speed_m_per_s > hpea_sweep::MAX_SPEED_M_PER_S {
            return Err(format!(
                "approach speed {} m/s is above the lumped model's range of [0, {}] m/s: not simulated",
                hpea_fmt::short(c.approach_speed_m_per_s),
                hpea_sweep::MAX_SPEED_M_PER_S
            ));
        }
        let d = c.lever_arm_m;
        if !(1e-3..=10.0).contains(&d) {
            return Err(format!(
                "the driving joint `{}` moves the contact point {} m per rad along the normal: outside the lumped model's contact distance range [0.001, 10] m (a joint pushing nearly along the contact line, or a grazing touch); no verdict",
                c.driving_joint,
                hpea_fmt::short(d)
            ));
        }
        let region = &self.cell.regions[c.region].params;
        let part_cover = self
            .cell
            .parts
            .iter()
            .find(|p| p.link == c.link)
            .map(|p| p.cover.stiffness_n_per_m);
        let mut base = self.base.clone();
        base.payload.mass_kg = 0.0;
        base.simulation.contact_distance_m = d;
        let free: Vec<String> = self.robot.free_joints().map(|j| j.name.clone()).collect();
        let joint = free
            .iter()
            .position(|n| *n == c.driving_joint)
            .ok_or_else(|| format!("no free joint `{}` drives the contact", c.driving_joint))?;
        let w = qdot[c.sample][joint];
        base.stop = Some(self.stop.impact_stop(
            self.base.stop.as_ref(),
            self.stop.deceleration_rad_per_s2(joint, &free, w),
        ));
        let own = match self.actuator_inertia {
            ActuatorInertia::Added => 0.0,
            ActuatorInertia::InUrdf => {
                // What eq. 30 adds for the actuator: it is linear in the link inertia, so the
                // actuator's share is m_R(I_link = m_u d^2) - m_u (a zero link inertia would
                // be refused by the pneumatic model, whose piston mass must stay below M_r).
                let mut p = base.clone();
                p.link.inertia_kg_m2 = m_u * d * d;
                hpea_impact::ContactPointModel::new(&p, actuator)
                    .map_err(|e| e.to_string())?
                    .equivalent_mass_kg
                    - m_u
            }
        };
        let link_mass = m_u - own;
        if link_mass.is_nan() || link_mass <= 0.0 {
            return Err(format!(
                "the reflected mass {} kg is not above the {} actuator's own {} kg at d = {} m (robot.actuator_inertia = \"in-urdf\")",
                hpea_fmt::short(m_u),
                actuator,
                hpea_fmt::short(own),
                hpea_fmt::short(d)
            ));
        }
        base.link.inertia_kg_m2 = link_mass * d * d;
        let spec = SweepSpec {
            base,
            actuators: vec![actuator],
            contact_points: vec![ContactPoint {
                label: region.name.clone(),
                contact_distance_m: d,
                body_region: region.region,
                constrained: region.constrained,
                surface: self.link_surfaces[c.link],
                cover_stiffness_n_per_m: part_cover,
                cover_thickness_m: self
                    .cell
                    .parts
                    .iter()
                    .find(|p| p.link == c.link)
                    .map(|p| p.cover.thickness_m),
            }],
            payloads_kg: vec![0.0],
            speeds_m_per_s: vec![c.approach_speed_m_per_s],
            pressure_measure: self.pressure_measure,
            limits: self.limits.clone(),
        };
        spec.validate().map_err(|e| e.to_string())?;
        Ok(spec)
    }

    /// The transient (free region) row: the two-body model with the cover (module docs).
    pub(crate) fn two_body_row(
        &self,
        trajectory: &Trajectory,
        c: &Contact,
        actuator: Actuator,
        qdot: &[Vec<f64>],
    ) -> Row {
        let mut row = self.empty_row(trajectory, c, actuator);
        let region = &self.cell.regions[c.region].params;
        let ct = ContactType::Transient;
        let out = (|| -> Result<(), String> {
            let spec = self.spec(c, actuator, qdot)?;
            let params = spec.params_for(&spec.point(0));
            let m_r = hpea_impact::ContactPointModel::new(&params, actuator)
                .map_err(|e| e.to_string())?
                .equivalent_mass_kg;
            let data = self.limits.region(region.region);
            let mu = hpea_iso15066::annex_a::reduced_mass_kg(data.effective_mass_kg, m_r)
                .map_err(|e| e.to_string())?;
            let k = params.contact.model().series_stiffness_n_per_m;
            let surface = self.link_surfaces[c.link];
            let judge = |v: f64| -> Result<
                (Outcome, f64, hpea_iso15066::PressureAssessment, String),
                String,
            > {
                let f = params.contact.model().two_body_peak_force_n(mu, v);
                let fc = self
                    .limits
                    .check_peak_force(region.region, ct, f)
                    .map_err(|e| e.to_string())?;
                let pa = hpea_iso15066::assess_pressure(
                    &self.limits,
                    &surface,
                    self.pressure_measure,
                    region.region,
                    ct,
                    f,
                )
                .map_err(|e| e.to_string())?;
                let verdict = pa.combined_with(fc.verdict());
                let mut note: Vec<String> = fc.note().map(str::to_string).into_iter().collect();
                note.extend(pa.note.clone());
                Ok((verdict, f, pa, note.join("; ")))
            };
            let v = c.approach_speed_m_per_s;
            let (verdict, f, pa, note) = judge(v)?;
            if !f.is_finite() {
                return Err(format!("non-finite two-body force {f} N"));
            }
            row.peak_force_n = Some(f);
            row.peak_pressure_pa = pa.checked_pa();
            row.verdict = verdict;
            row.note = if note.is_empty() {
                format!(
                    "two-body model with the cover (m_R = {} kg, mu = {} kg, k = {} N/m)",
                    hpea_fmt::short(m_r),
                    hpea_fmt::short(mu),
                    hpea_fmt::short(k)
                )
            } else {
                note
            };
            row.annex_a_max_speed_m_per_s = row.limit_n.and_then(|l| {
                hpea_iso15066::annex_a::max_permissible_speed_from_force_m_per_s(
                    l,
                    mu,
                    data.spring_constant_n_per_m,
                )
                .ok()
            });
            // The largest passing speed: force and pressure grow with v, so the passing
            // speeds are an interval from 0; bisect its end.
            if judge(1e-9)?.0 != Outcome::Pass {
                row.note.push_str("; no speed passes");
                return Ok(());
            }
            let (mut lo, mut hi) = (1e-9, 1.0);
            while judge(hi)?.0 == Outcome::Pass {
                lo = hi;
                hi *= 2.0;
                if hi > 1e3 {
                    break;
                }
            }
            for _ in 0..200 {
                if (hi - lo) <= 1e-9 * hi {
                    break;
                }
                let mid = 0.5 * (lo + hi);
                if judge(mid)?.0 == Outcome::Pass {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            row.max_speed_m_per_s = Some(lo);
            row.speed_scale = Some(lo / v);
            Ok(())
        })();
        if let Err(msg) = out {
            row.verdict = Outcome::Error;
            row.note = format!("not evaluated: {msg}");
        }
        row
    }

    pub(crate) fn row(
        &self,
        trajectory: &Trajectory,
        c: &Contact,
        actuator: Actuator,
        eval: &Evaluated,
        search: &Result<MaxSpeed, String>,
    ) -> Row {
        let mut row = self.empty_row(trajectory, c, actuator);
        let e = match eval {
            Ok((e, stop)) => {
                (
                    row.detector,
                    row.detection_time_s,
                    row.stop_category,
                    row.stop_deceleration_rad_per_s2,
                ) = *stop;
                e
            }
            Err(msg) => {
                row.note = format!("not evaluated: {msg}");
                return row;
            }
        };
        row.peak_force_n = e.peak_force_n;
        row.limit_n = e.limit_n;
        row.peak_pressure_pa = e.peak_pressure_pa;
        row.pressure_limit_pa = e.pressure_limit_pa;
        row.verdict = e.verdict;
        row.note = e.note.clone();
        let v = c.approach_speed_m_per_s;
        match search {
            Ok(ms) => {
                row.max_speed_m_per_s = ms.max_speed_m_per_s;
                row.annex_a_max_speed_m_per_s = ms.annex_a_max_speed_m_per_s;
                row.speed_scale = ms.max_speed_m_per_s.map(|m| m / v);
                let mut notes = Vec::new();
                if !ms.note.is_empty() && !ms.converged {
                    notes.push(format!("speed scale: {}", ms.note));
                }
                let checked = every_lower_speed_passes(row.verdict, row.speed_scale);
                if checked != row.verdict {
                    row.verdict = checked;
                    notes.push(slower_approach_fails(
                        v,
                        ms.lowest_non_pass_m_per_s.map(|u| {
                            (
                                ms.lowest_non_pass_verdict
                                    .map_or("-".to_string(), |o| o.to_string()),
                                u,
                            )
                        }),
                    ));
                }
                if !notes.is_empty() {
                    if !row.note.is_empty() {
                        row.note.push_str("; ");
                    }
                    row.note.push_str(&notes.join("; "));
                }
            }
            Err(msg) => {
                if row.verdict == Outcome::Pass {
                    row.verdict = Outcome::Inconclusive;
                }
                row.note.push_str(&format!("; no speed scale: {msg}"));
            }
        }
        row
    }

    /// A row judged by a model that leaves out the rest of the arm (the driving joint's
    /// lumped model: the other joints rigid, no gravity; or the closed-form two-body model):
    /// not a PASS. Its PASS is INCONCLUSIVE and says why.
    pub(crate) fn lumped_is_not_a_pass(mut row: Row) -> Row {
        if row.verdict == Outcome::Pass {
            row.verdict = Outcome::Inconclusive;
            if !row.note.is_empty() {
                row.note.push_str("; ");
            }
            row.note.push_str(&format!(
                "judged by the {} actuator's lumped model on the driving joint alone (the other joints rigid, no gravity): the whole-arm model has electric joint drives only, so this is not a PASS",
                row.actuator
            ));
        }
        row
    }
}
