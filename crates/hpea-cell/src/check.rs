//! The power-and-force-limiting check of a whole trajectory (issue 10).
//!
//! For every sample of the motion, every link that can reach a body region along its
//! instantaneous motion within the reach horizon ([`crate::StopParams::horizon_s`]: the
//! reaction time plus the stopping time) gives a **contact**: the point on the link's
//! cover, the normal `n` into the region, the approach speed `v = v_point . n` (only
//! `v > 0`, the part moving into the region, is a contact), the reflected mass along `n`
//! (Khatib 1995, [`hpea_robot::Configuration::reflected_mass`]; it holds the links, the
//! payload and the armature of the URDF), and the lever arm `d = |J_i . n|` of the
//! **driving joint** `i`, the free joint contributing most to `v`.
//!
//! A contact with a **free** region (transient) is the two-body model of ISO/TS 15066 Annex A
//! with the cover: the peak force `F = v sqrt(mu k)` of two masses on the cover and region
//! springs in series (`k = K_c K_h / (K_c + K_h)`, `mu = (1/m_H + 1/m_R)^-1`, `m_R` the
//! robot's mass at the contact as below, `m_H` and `K_h` the region's Table A.3 values),
//! checked against the transient limit with the pressure from that force; the peak is
//! exact for that model and grows with `v`, so the speed scale is where force or pressure
//! first reaches its limit (bisection to 1e-9). The actuator and its controller cannot act
//! within the few milliseconds of a free impact's peak (the lumped model's free-body runs
//! confirm it for the paper's arm) and the body recoils afterwards, which the lumped model
//! with a drive that keeps pushing does not settle.
//!
//! A contact with a **constrained** region (clamping) is an impact of this project's lumped
//! model (`hpea-impact`, the scenario's actuator and its controller and force limit on the
//! driving joint) that reacts by the robot's protective stop
//! ([`crate::StopParams::impact_stop`]): `[robot.stop]`'s IEC 60204-1 category and reaction
//! time, the driving joint's braking deceleration at its speed at the sample
//! ([`crate::StopParams::deceleration_rad_per_s2`]) for categories 1 and 2, and the
//! detector of the scenario's `[stop]` or, without one, the momentum observer a category
//! alone detects with; each row states the detector, the detection time, the category and
//! the deceleration. The
//! joint inertia is `m_u d^2`, so that eq. 30 gives the robot's reflected mass plus the
//! actuator's own inertia over `d^2`, the contact distance is `d`, the cover's stiffness is
//! the link's, the region's Annex A spring constant (and, for a free region, its effective
//! mass: the two-body transient contact) come from the limit set. The peak force, the
//! pressure and the verdict are those of `hpea sweep` for that point
//! ([`hpea_sweep::evaluate`]; the impacts of all rows are simulated [`hpea_impact::batch::LANES`]
//! at a time through [`Simulator::simulate_many`], the lumped model's lanes, each bit for bit
//! the impact alone), and the **speed scale** is `v_max / v`, `v_max` the largest
//! permissible speed of `hpea max-speed` for the same point ([`hpea_sweep::max_speed`]: every
//! speed from the search start up passes). A sample whose own speed passes while a slower
//! one does not (speed scale below 1) is INCONCLUSIVE, not a PASS: a contact at a slower
//! approach speed (an oblique hit, a slowed robot) is just as possible.
//!
//! The trivial motion (one joint of the paper's arm moving at constant speed, a region
//! straight ahead) thus equals `hpea max-speed` at that contact point (validation case
//! `trajectory_check_equals_max_speed`).
//!
//! What the check does not do: it evaluates each sample with the velocity of the segment
//! that starts there (the last sample with the one that ends there); it does not re-cast
//! the motion at the scaled speed (a faster motion reaches farther in the same horizon);
//! the other joints' actuators and their controllers are rigid (their links' inertia enters
//! through `m_u`).

use std::collections::BTreeMap;
use std::sync::Arc;

use hpea_contact::{ContactSurface, PressureMeasure};
use hpea_impact::{Actuator, ImpactParams, Simulator};
use hpea_iso15066::{BodyRegion, ContactType, LimitSet, Outcome};
use hpea_robot::{JointKind, Robot, Trajectory, Unit};
use hpea_sweep::{DesignPoint, MaxSpeed, PointResult, SpeedSearch, SweepSpec};
use rayon::prelude::*;
use serde::Serialize;

use crate::error::CellError;
use crate::geometry::Cell;
use crate::params::StopParams;

/// Where the driving actuator's own rotating inertia is (eq. 30's `I_actuator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActuatorInertia {
    /// Not in the URDF (which states the links, as URDFs do): the impact model adds the
    /// scenario's actuator inertia on the driving joint, as eq. 30 does. The default.
    #[default]
    Added,
    /// Already in the URDF (e.g. `robots/hpea-paper-arm.urdf`, whose output link carries
    /// the pneumatic actuator's 0.018 kg m^2): the impact model's own share is taken off the
    /// reflected mass, so that eq. 30 gives the URDF's `m_u`.
    InUrdf,
}

/// Approach speeds at or below this are not a contact (the part is not moving into the
/// region), m/s.
pub const MIN_APPROACH_SPEED_M_PER_S: f64 = 1e-6;

/// Everything a check needs besides the motion.
pub struct Check<'a> {
    /// The robot (with its payload attached).
    pub robot: &'a Robot,
    /// Its parts and the person's regions.
    pub cell: &'a Cell,
    /// The stop behaviour (the reach horizon).
    pub stop: &'a StopParams,
    /// The impact model's parameters (the scenario's), before the contact is mapped in.
    pub base: ImpactParams,
    /// The actuators checked, each on the driving joint.
    pub actuators: Vec<Actuator>,
    /// The contact surface of each link (index into [`Robot::links`]) for the pressure.
    pub link_surfaces: Vec<ContactSurface>,
    /// How the pressure maps to the 1 cm^2 measuring area.
    pub pressure_measure: PressureMeasure,
    /// The limit set.
    pub limits: Arc<LimitSet>,
    /// The speed search behind each speed scale.
    pub search: SpeedSearch,
    /// Whether the URDF already holds the driving actuator's rotating inertia.
    pub actuator_inertia: ActuatorInertia,
    /// The whole-arm model's drives and options (`[robot.drives]`).
    pub whole_arm: crate::arm::WholeArm,
}

/// One contact found along the motion (before any actuator is simulated).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Contact {
    /// Sample index.
    pub sample: usize,
    /// Link index.
    pub link: usize,
    /// Region index.
    pub region: usize,
    /// Time of impact along the instantaneous motion, s.
    pub time_to_contact_s: f64,
    /// The point on the cover, link frame, m.
    pub point_link_m: [f64; 3],
    /// The point in the base frame at the sample, m.
    pub point_base_m: [f64; 3],
    /// The unit normal into the region, base frame.
    pub normal: [f64; 3],
    /// Where the touch happens along the instantaneous motion (base frame, at the time of
    /// impact), m.
    pub touch_base_m: [f64; 3],
    /// `v_point . n`, m/s.
    pub approach_speed_m_per_s: f64,
    /// Reflected mass along the normal, kg (or the error that prevented it).
    pub reflected_mass_kg: Result<f64, String>,
    /// Lever arm of the driving joint, m.
    pub lever_arm_m: f64,
    /// The driving joint's name.
    pub driving_joint: String,
    /// Why the driving joint cannot carry the actuator model (a prismatic joint), if so.
    pub driving_problem: Option<String>,
    /// The part already overlaps the region at the sample (the programmed pose penetrates
    /// the person).
    pub penetrating: bool,
}

/// One row of `results.csv`: a contact judged for one actuator.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// Sample index.
    pub sample: usize,
    /// Sample time, s.
    pub time_s: f64,
    /// Segment of the motion.
    pub segment: String,
    /// Actuator.
    pub actuator: Actuator,
    /// Link name.
    pub link: String,
    /// Region name in the cell.
    pub region: String,
    /// ISO/TS 15066 body region.
    pub body_region: BodyRegion,
    /// Whether the region is constrained.
    pub constrained: bool,
    /// quasi-static or transient.
    pub contact_type: ContactType,
    /// The contact, geometry and mass.
    pub contact: Contact,
    /// Peak contact force, N.
    pub peak_force_n: Option<f64>,
    /// The force limit, N.
    pub limit_n: Option<f64>,
    /// Peak pressure, Pa.
    pub peak_pressure_pa: Option<f64>,
    /// Pressure limit, Pa.
    pub pressure_limit_pa: Option<f64>,
    /// The verdict (module docs).
    pub verdict: Outcome,
    /// The largest permissible approach speed at this contact, m/s.
    pub max_speed_m_per_s: Option<f64>,
    /// `max_speed / approach_speed`: the largest factor on the motion's speed that passes.
    pub speed_scale: Option<f64>,
    /// ISO/TS 15066 Annex A speed for the same reflected mass and region (two-body, no
    /// cover), m/s.
    pub annex_a_max_speed_m_per_s: Option<f64>,
    /// Why the verdict is not PASS, and what bounds the speed scale.
    pub note: String,
    /// A clamped contact's protective stop: its collision detector (None: a free region,
    /// or not simulated).
    pub detector: Option<hpea_impact::Detector>,
    /// When the detector fired, from contact onset, s (None: it never fired).
    pub detection_time_s: Option<f64>,
    /// The stop category (IEC 60204-1) the clamped contact's impact used.
    pub stop_category: Option<u8>,
    /// The deceleration of stop categories 1 and 2 on the driving joint, rad/s^2
    /// ([`crate::StopParams::deceleration_rad_per_s2`]).
    pub stop_deceleration_rad_per_s2: Option<f64>,
    /// Which model judged the row: `whole-arm` (every joint's drive, gravity, the whole
    /// arm's mass), `driving-joint` (the lumped model on the driving joint alone), or `none`
    /// (a pose inside the person at no approach speed: not simulated, INCONCLUSIVE).
    pub model: &'static str,
    /// A clamped contact's static clamp bound: the largest force the arm can press along
    /// the normal at rest with every drive within its limit, gravity included, N
    /// ([`hpea_arm::static_clamp_force`]).
    pub static_clamp_force_n: Option<f64>,
    /// The simulated force left on the body once the run came to rest (after the stop), N.
    pub force_left_n: Option<f64>,
    /// The standard's figure beside the verdict: the ISO/TS 15066 Annex A two-body peak
    /// force with the cover in series at the row's speed (free regions), N. Never the verdict.
    pub two_body_force_n: Option<f64>,
}

/// What a clamped contact's impact says about its protective stop: the detector, when it
/// fired, the category and the deceleration (the columns of [`Row`]).
pub(crate) type StopOutcome = (
    Option<hpea_impact::Detector>,
    Option<f64>,
    Option<u8>,
    Option<f64>,
);

/// A clamped contact's impact, assessed, with what it says of its stop; or why there is none.
pub(crate) type Evaluated = Result<(PointResult, StopOutcome), String>;

/// The worst row of a group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Worst {
    /// Rows in the group.
    pub rows: usize,
    /// The worst verdict.
    pub verdict: Outcome,
    /// The smallest speed scale (None: some row has no passing speed).
    pub speed_scale: Option<f64>,
    /// Index (in the rows) of the row with the worst verdict, the lowest speed scale first.
    pub worst_row: usize,
}

/// The summary of a check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Samples checked.
    pub samples: usize,
    /// Contacts found (sample x link x region).
    pub contacts: usize,
    /// Rows (contacts x actuators).
    pub rows: usize,
    /// The verdict over every row; PASS with no rows means no region is reachable.
    pub verdict: Outcome,
    /// Why the verdict is what it is.
    pub note: String,
    /// The smallest speed scale over every row (None: a row has no passing speed, or there
    /// are no rows).
    pub speed_scale: Option<f64>,
    /// Per segment, in order of first appearance.
    pub segments: Vec<(String, Option<Worst>)>,
    /// Per region of the cell, in cell order.
    pub regions: Vec<(String, Option<Worst>)>,
    /// The shortest and longest reach horizon used, s.
    pub horizon_s: [f64; 2],
}

/// The result of a check.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckResult {
    /// One row per contact and actuator, in (sample, link, region, actuator) order.
    pub rows: Vec<Row>,
    /// The summary.
    pub summary: Summary,
    /// The joint velocity used at each sample.
    pub qdot: Vec<Vec<f64>>,
}

/// A row's verdict once its speed scale is known: a PASS at the row's own approach speed is
/// only a PASS if every slower approach passes too (speed scale at least 1), since a
/// contact at a lower speed (an oblique hit, a slowed robot) is just as possible; otherwise
/// it is INCONCLUSIVE. Every other verdict stands.
pub(crate) fn every_lower_speed_passes(verdict: Outcome, speed_scale: Option<f64>) -> Outcome {
    if verdict == Outcome::Pass && speed_scale.is_none_or(|s| s.is_nan() || s < 1.0) {
        Outcome::Inconclusive
    } else {
        verdict
    }
}

/// The note of a row that passes at its own approach speed `v` while a slower one does not
/// (`lowest`: that verdict and speed, when the search found one).
pub(crate) fn slower_approach_fails(v: f64, lowest: Option<(String, f64)>) -> String {
    format!(
        "passes at its approach speed of {} m/s, but a slower approach does not{}",
        hpea_fmt::short(v),
        lowest
            .map(|(verdict, u)| format!(" ({verdict} at {} m/s)", hpea_fmt::short(u)))
            .unwrap_or_default()
    )
}

impl Check<'_> {
    /// The joint velocity of each sample (module docs).
    pub fn velocities(trajectory: &Trajectory) -> Vec<Vec<f64>> {
        let n = trajectory.time_s.len();
        (0..n)
            .map(|k| trajectory.segment_velocity(k.min(n - 2)))
            .collect()
    }

    /// The contacts of every sample, in (sample, link, region) order.
    pub fn contacts(
        &self,
        trajectory: &Trajectory,
        progress: &(dyn Fn() + Sync),
    ) -> Result<(Vec<Contact>, [f64; 2]), CellError> {
        self.contacts_with(trajectory, &Self::velocities(trajectory), progress)
    }

    /// [`Check::contacts`] with the joint velocities of [`Check::velocities`] given.
    fn contacts_with(
        &self,
        trajectory: &Trajectory,
        qdot: &[Vec<f64>],
        progress: &(dyn Fn() + Sync),
    ) -> Result<(Vec<Contact>, [f64; 2]), CellError> {
        let per_sample: Vec<Result<(Vec<Contact>, f64), CellError>> = (0..trajectory.time_s.len())
            .into_par_iter()
            .map(|k| {
                let r = self.sample_contacts(k, &trajectory.q[k], &qdot[k]);
                progress();
                r
            })
            .collect();
        let mut out = Vec::new();
        let mut horizon = [f64::INFINITY, 0.0f64];
        for r in per_sample {
            let (c, h) = r?;
            horizon = [horizon[0].min(h), horizon[1].max(h)];
            out.extend(c);
        }
        Ok((out, horizon))
    }

    fn sample_contacts(
        &self,
        k: usize,
        q: &[f64],
        qdot: &[f64],
    ) -> Result<(Vec<Contact>, f64), CellError> {
        let config = self.robot.configuration(q, qdot)?;
        let free: Vec<&hpea_robot::Joint> = self.robot.free_joints().collect();
        let names: Vec<String> = free.iter().map(|j| j.name.clone()).collect();
        let horizon = self.stop.horizon_s(qdot, &names);
        let touches = self.cell.touches(&config, horizon)?;
        let mut out = Vec::new();
        for t in touches {
            if let Some(reason) = t.unresolved {
                // The cast could not follow the motion (`geometry::MAX_CAST_STEPS`): a
                // contact without numbers, whose rows are ERROR with the reason.
                let nan = [f64::NAN; 3];
                out.push(Contact {
                    sample: k,
                    link: t.link,
                    region: t.region,
                    time_to_contact_s: f64::NAN,
                    point_link_m: nan,
                    point_base_m: nan,
                    normal: nan,
                    touch_base_m: nan,
                    approach_speed_m_per_s: f64::NAN,
                    reflected_mass_kg: Err(reason),
                    lever_arm_m: f64::NAN,
                    driving_joint: String::new(),
                    driving_problem: None,
                    penetrating: false,
                });
                continue;
            }
            let x = (config.link_pose(t.link) * hpea_robot::Point3::from(t.point_link_m)).coords;
            let v = config.velocity_at(t.link, &x).dot(&t.normal);
            // A part inside a region at the sample (the programmed pose penetrates the
            // person) that is not moving into it is still a contact: it is judged
            // INCONCLUSIVE below, never dropped.
            let penetrating = t.time_s == 0.0;
            if (v.is_nan() || v <= MIN_APPROACH_SPEED_M_PER_S) && !penetrating {
                continue;
            }
            let n = Unit::new_normalize(t.normal);
            let rm = config.reflected_mass(t.link, &t.point_link_m, &n);
            let (m_u, jac) = match rm {
                Ok(r) => (Ok(r.reflected_mass_kg), Some(r.jacobian)),
                Err(e) => (Err(e.to_string()), None),
            };
            let (mut lever, mut driving, mut problem) = (0.0, String::new(), None);
            if let Some(jac) = jac {
                let mut best = 0.0;
                for (i, j) in free.iter().enumerate() {
                    let along = jac.column(i).dot(&t.normal);
                    let part = along * qdot[i];
                    if part > best {
                        best = part;
                        lever = along.abs();
                        driving = j.name.clone();
                        problem = (j.kind == JointKind::Prismatic).then(|| {
                            format!("the driving joint `{}` is prismatic: the actuator models are rotary", j.name)
                        });
                    }
                }
            }
            out.push(Contact {
                sample: k,
                link: t.link,
                region: t.region,
                time_to_contact_s: t.time_s,
                point_link_m: t.point_link_m.into(),
                point_base_m: x.into(),
                normal: t.normal.into(),
                touch_base_m: t.touch_base_m.into(),
                approach_speed_m_per_s: v,
                reflected_mass_kg: m_u,
                lever_arm_m: lever,
                driving_joint: driving,
                driving_problem: problem,
                penetrating,
            });
        }
        Ok((out, horizon))
    }

    /// Runs the check over `trajectory` with `sim` (the lumped model for this version).
    /// `progress` is called once per sample and once per contact evaluated.
    pub fn run(
        &self,
        trajectory: &Trajectory,
        sim: &dyn Simulator,
        progress: &(dyn Fn() + Sync),
    ) -> Result<CheckResult, CellError> {
        self.run_cancellable(trajectory, sim, progress, &|| false)
    }

    /// [`Check::run`] that stops with [`CellError::Cancelled`] once `cancel` returns true:
    /// it is asked before each speed search and each group of up to
    /// [`hpea_impact::batch::LANES`] impacts (the slow part; a search or a group under way
    /// finishes first), so a cancelled run returns within about one search.
    pub fn run_cancellable(
        &self,
        trajectory: &Trajectory,
        sim: &dyn Simulator,
        progress: &(dyn Fn() + Sync),
        cancel: &(dyn Fn() -> bool + Sync),
    ) -> Result<CheckResult, CellError> {
        if self.link_surfaces.len() != self.robot.links.len() {
            return Err(CellError::Check {
                message: "one contact surface per link is needed".into(),
            });
        }
        let qdot = Self::velocities(trajectory);
        let (contacts, horizon) = self.contacts_with(trajectory, &qdot, progress)?;
        let jobs: Vec<(usize, Actuator)> = (0..contacts.len())
            .flat_map(|i| self.actuators.iter().map(move |&a| (i, a)))
            .collect();
        // The speed searches, once per distinct contact (bit-equal inputs give equal answers).
        let mut keys: BTreeMap<(Actuator, [u64; 2], usize, usize), usize> = BTreeMap::new();
        let mut key_of = Vec::with_capacity(jobs.len());
        for &(i, a) in &jobs {
            let c = &contacts[i];
            let m = c
                .reflected_mass_kg
                .as_ref()
                .map_or(u64::MAX, |m| m.to_bits());
            let key = (a, [m, c.lever_arm_m.to_bits()], c.link, c.region);
            let n = keys.len();
            key_of.push(*keys.entry(key).or_insert(n));
        }
        let mut unique: Vec<(usize, Actuator)> = vec![(0, Actuator::Electric); keys.len()];
        for (j, &k) in key_of.iter().enumerate() {
            unique[k] = jobs[j];
        }
        // Not simulated: a pose inside the person at no approach speed (judged INCONCLUSIVE),
        // and free regions (the closed form).
        let resting = |i: usize| {
            let c = &contacts[i];
            c.penetrating
                && (c.approach_speed_m_per_s.is_nan()
                    || c.approach_speed_m_per_s <= MIN_APPROACH_SPEED_M_PER_S)
        };
        // The whole-arm model judges every electric contact (issue 23); the other actuators
        // have no joint-level model of their own here and keep the driving joint's lumped
        // model, at best INCONCLUSIVE ([`Check::lumped_is_not_a_pass`]).
        let whole = |i: usize, a: Actuator| a == Actuator::Electric && !resting(i);
        let free =
            |i: usize| resting(i) || !self.cell.regions[contacts[i].region].params.constrained;
        let searches: Vec<Result<MaxSpeed, String>> = unique
            .par_iter()
            .map(|&(i, a)| {
                if free(i) || whole(i, a) || cancel() {
                    return Err("two-body, whole-arm or cancelled".into());
                }
                let r = self.spec(&contacts[i], a, &qdot).and_then(|spec| {
                    hpea_sweep::max_speed(&spec, a, 0, 0.0, sim, &self.search)
                        .map_err(|e| e.to_string())
                });
                progress();
                r
            })
            .collect();
        // The impacts at the programmed speeds, [`hpea_impact::batch::LANES`] at a time
        // through `Simulator::simulate_many` (the lumped model integrates them side by side
        // in lanes, each bit for bit the impact `simulate` gives).
        let mut evaluated: Vec<Evaluated> = Vec::with_capacity(jobs.len());
        let mut pending: Vec<(usize, SweepSpec, DesignPoint, ImpactParams)> = Vec::new();
        for (j, &(i, a)) in jobs.iter().enumerate() {
            if free(i) || whole(i, a) {
                evaluated.push(Err("two-body or whole-arm".into()));
                continue;
            }
            match self.spec(&contacts[i], a, &qdot) {
                Ok(spec) => {
                    let point = spec.point(0);
                    let params = spec.params_for(&point);
                    pending.push((j, spec, point, params));
                    evaluated.push(Err("not simulated".into()));
                }
                Err(e) => evaluated.push(Err(e)),
            }
        }
        // One kind per group where possible (lanes integrate one actuator kind at a time).
        pending.sort_by_key(|(j, ..)| jobs[*j].1);
        let simulated: Vec<(usize, Evaluated)> = pending
            .par_chunks(hpea_impact::batch::LANES)
            .flat_map_iter(|chunk| {
                if cancel() {
                    return chunk
                        .iter()
                        .map(|(j, ..)| (*j, Err("cancelled".to_string())))
                        .collect::<Vec<_>>();
                }
                let many: Vec<(&ImpactParams, Actuator)> =
                    chunk.iter().map(|(j, _, _, p)| (p, jobs[*j].1)).collect();
                // One result per impact, or an error for each (`simulate_each`).
                hpea_impact::simulate_each(sim, &many)
                    .into_iter()
                    .zip(chunk)
                    .map(|(simulated, (j, spec, point, params))| {
                        // `hpea_sweep::evaluate`, keeping what the impact says of its stop.
                        let stop = params.stop.as_ref();
                        let outcome = (
                            stop.and_then(|s| s.detector()),
                            simulated.as_ref().ok().and_then(|r| r.detection_time_s),
                            stop.and_then(|s| s.category).map(u8::from),
                            stop.map(|s| s.deceleration_rad_per_s2),
                        );
                        let row = hpea_sweep::assess_point(spec, point, simulated);
                        (*j, Ok((row, outcome)))
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        for (j, r) in simulated {
            evaluated[j] = r;
        }
        // The whole-arm rows, each with its own speed search.
        let mut arm_rows: Vec<Option<Row>> = jobs
            .par_iter()
            .map(|&(i, a)| {
                if !whole(i, a) {
                    return None;
                }
                if cancel() {
                    return Some(self.empty_row(trajectory, &contacts[i], a));
                }
                let row = self.whole_arm_row(trajectory, &contacts[i], &qdot);
                progress();
                Some(row)
            })
            .collect();
        if cancel() {
            return Err(CellError::Cancelled);
        }
        let mut rows = Vec::with_capacity(jobs.len());
        for (j, &(i, a)) in jobs.iter().enumerate() {
            if let Some(row) = arm_rows[j].take() {
                rows.push(row);
                continue;
            }
            rows.push(if resting(i) {
                let mut row = self.empty_row(trajectory, &contacts[i], a);
                row.model = "none";
                row.verdict = Outcome::Inconclusive;
                row.note = format!(
                    "the programmed pose puts {} inside region {} with no approach speed ({} m/s): a clamping at rest is not modelled; the path goes through the person, move it or the region",
                    row.link,
                    row.region,
                    hpea_fmt::short(contacts[i].approach_speed_m_per_s)
                );
                row
            } else if free(i) {
                Self::lumped_is_not_a_pass(self.two_body_row(trajectory, &contacts[i], a, &qdot))
            } else {
                Self::lumped_is_not_a_pass(self.row(
                    trajectory,
                    &contacts[i],
                    a,
                    &evaluated[j],
                    &searches[key_of[j]],
                ))
            });
        }
        let summary = self.summarise(trajectory, contacts.len(), &rows, horizon);
        Ok(CheckResult {
            rows,
            summary,
            qdot,
        })
    }

    /// A row with the contact and the limits, no result yet (an ERROR until filled in).
    pub(crate) fn empty_row(
        &self,
        trajectory: &Trajectory,
        c: &Contact,
        actuator: Actuator,
    ) -> Row {
        let region = &self.cell.regions[c.region].params;
        let ct = if region.constrained {
            ContactType::QuasiStatic
        } else {
            ContactType::Transient
        };
        Row {
            sample: c.sample,
            time_s: trajectory.time_s[c.sample],
            segment: trajectory.segment[c.sample].clone(),
            actuator,
            link: self.robot.links[c.link].name.clone(),
            region: region.name.clone(),
            body_region: region.region,
            constrained: region.constrained,
            contact_type: ct,
            contact: c.clone(),
            peak_force_n: None,
            limit_n: self.limits.force_limit_n(region.region, ct),
            peak_pressure_pa: None,
            pressure_limit_pa: self.limits.pressure_limit_pa(region.region, ct),
            verdict: Outcome::Error,
            max_speed_m_per_s: None,
            speed_scale: None,
            annex_a_max_speed_m_per_s: None,
            note: String::new(),
            detector: None,
            detection_time_s: None,
            stop_category: None,
            stop_deceleration_rad_per_s2: None,
            model: "driving-joint",
            static_clamp_force_n: None,
            force_left_n: None,
            two_body_force_n: None,
        }
    }

    fn summarise(
        &self,
        trajectory: &Trajectory,
        contacts: usize,
        rows: &[Row],
        horizon: [f64; 2],
    ) -> Summary {
        let group = |pick: &dyn Fn(&Row) -> bool| -> Option<Worst> {
            let mut w: Option<Worst> = None;
            let mut min_scale: Option<Option<f64>> = None;
            for (i, r) in rows.iter().enumerate() {
                if !pick(r) {
                    continue;
                }
                min_scale = Some(match (min_scale, r.speed_scale) {
                    (None, s) => s,
                    (Some(None), _) | (Some(_), None) => None,
                    (Some(Some(a)), Some(b)) => Some(a.min(b)),
                });
                let worse = match &w {
                    None => true,
                    Some(b) => {
                        let br = &rows[b.worst_row];
                        r.verdict > b.verdict
                            || (r.verdict == b.verdict
                                && r.speed_scale.unwrap_or(-1.0) < br.speed_scale.unwrap_or(-1.0))
                    }
                };
                let count = w.as_ref().map_or(0, |b| b.rows) + 1;
                if worse {
                    w = Some(Worst {
                        rows: count,
                        verdict: r.verdict,
                        speed_scale: None,
                        worst_row: i,
                    });
                } else if let Some(b) = &mut w {
                    b.rows = count;
                }
            }
            if let Some(b) = &mut w {
                b.speed_scale = min_scale.flatten();
            }
            w
        };
        let mut segments: Vec<String> = Vec::new();
        for s in &trajectory.segment {
            if !segments.contains(s) {
                segments.push(s.clone());
            }
        }
        let all = group(&|_| true);
        let (verdict, note) = match &all {
            None => (
                Outcome::Pass,
                "no body region is reachable along the motion within the reach horizon (reaction plus stopping time)".to_string(),
            ),
            Some(w) => (
                w.verdict,
                match w.verdict {
                    Outcome::Pass => format!("every one of {} rows passes", w.rows),
                    _ => {
                        let r = &rows[w.worst_row];
                        let mut text = format!(
                            "worst: {} at t = {} s ({}), {} on {} ({}), {} N against a limit of {}",
                            r.verdict,
                            hpea_fmt::short(r.time_s),
                            r.segment,
                            r.link,
                            r.region,
                            r.body_region,
                            r.peak_force_n.map_or("-".to_string(), |f| format!("{f:.1}")),
                            r.limit_n.map_or("none (not permissible)".to_string(), |l| format!("{l} N"))
                        );
                        if !r.note.is_empty() {
                            text.push_str(&format!(": {}", r.note));
                        }
                        text
                    }
                },
            ),
        };
        // A PASS says what it covers: rows whose pressure was not assessed (no contact
        // surface) passed by force only.
        let force_only = rows.iter().filter(|r| r.peak_pressure_pa.is_none()).count();
        let note = if force_only > 0 && verdict == Outcome::Pass {
            format!(
                "{note}; force only for {force_only} of {} rows: pressure not assessed (no contact surface given)",
                rows.len()
            )
        } else {
            note
        };
        Summary {
            samples: trajectory.time_s.len(),
            contacts,
            rows: rows.len(),
            verdict,
            note,
            speed_scale: all.as_ref().and_then(|w| w.speed_scale),
            segments: segments
                .iter()
                .map(|s| (s.clone(), group(&|r: &Row| &r.segment == s)))
                .collect(),
            regions: self
                .cell
                .regions
                .iter()
                .map(|g| {
                    (
                        g.params.name.clone(),
                        group(&|r: &Row| r.region == g.params.name),
                    )
                })
                .collect(),
            horizon_s: if horizon[0].is_finite() {
                horizon
            } else {
                [0.0, 0.0]
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A PASS whose slower approaches do not all pass (speed scale below 1, none, or not a
    /// number) is not a PASS; every other verdict stands.
    #[test]
    fn a_pass_needs_every_lower_speed_to_pass() {
        for scale in [None, Some(0.0), Some(0.999), Some(f64::NAN)] {
            assert_eq!(
                every_lower_speed_passes(Outcome::Pass, scale),
                Outcome::Inconclusive,
                "{scale:?}"
            );
        }
        assert_eq!(
            every_lower_speed_passes(Outcome::Pass, Some(1.0)),
            Outcome::Pass
        );
        assert_eq!(
            every_lower_speed_passes(Outcome::Pass, Some(3.2)),
            Outcome::Pass
        );
        for v in [
            Outcome::Fail,
            Outcome::Inconclusive,
            Outcome::NotPermissible,
            Outcome::Error,
        ] {
            assert_eq!(every_lower_speed_passes(v, Some(5.0)), v);
            assert_eq!(every_lower_speed_passes(v, None), v);
        }
    }
}
