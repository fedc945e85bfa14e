//! Many impacts in lockstep: the lumped engine in lanes.
//!
//! [`simulate_batch`] integrates impacts of one kind (pneumatic or not, constrained or free
//! body, one contact-damping kind) side by side, [`LANES`] at a time, structure of arrays:
//! the velocity-Verlet steps between controller events ([`crate::sim`]'s segment, the one
//! description of the step, generic over [`Real`]) run on a vector of lanes ([`Lanes`]),
//! with the branches of the contact law, Karnopp friction and the contact bookkeeping as
//! masks and selects. Everything that happens at a controller event (the sampled
//! controllers, the delayed pneumatic force, saturation, the protective stop, the settling
//! criterion of [`crate::settle`]) stays the scalar code of [`crate::simulate`], run per
//! lane at its own events. A lane whose run has ended (settled, unbounded, or its window
//! over) is refilled from the queue at once; lanes with no work left are masked.
//!
//! # Bit-identical to the scalar path
//! Every lane performs the scalar run's IEEE-754 operations in the same order (no fused
//! multiply-add, no reassociation: Rust never contracts floating-point expressions), so each
//! result equals [`crate::simulate`]'s field for field, bit for bit; a property test holds
//! the two equal over random points, speeds, contact distances, dampings, stops and
//! observations. The results are therefore also the same whatever the grouping, the lane
//! count or the thread count.
//!
//! # Vector code
//! [`Lanes`] is a plain array the compiler vectorises (each operation a lane-wise loop; the
//! masks are all-ones or all-zeros words, so a select is a blend). On x86-64 the lane
//! segment is also compiled for AVX2 and chosen at run time when the processor has it (the
//! same operations, four lanes per register instead of two).

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

use hpea_contact::real::{ContactLaw, DampingLaw, Real};

use crate::error::ImpactError;
use crate::model::Actuator;
use crate::params::ImpactParams;
use crate::sim::{simulate, Eval, Forces, ImpactResult, Observer, Run, RunOptions, State};

/// How many impacts one lane vector integrates in lockstep.
pub const LANES: usize = 8;

/// `N` real numbers side by side; every operation is the `f64` operation per lane.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(64))]
pub struct Lanes<const N: usize>(pub [f64; N]);

/// One truth value per lane: all bits set (true) or clear (false).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C, align(64))]
pub struct LaneMask<const N: usize>(pub [u64; N]);

impl<const N: usize> Lanes<N> {
    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Lanes(std::array::from_fn(|i| f(self.0[i], o.0[i])))
    }
    #[inline(always)]
    fn cmp(self, o: Self, f: impl Fn(f64, f64) -> bool) -> LaneMask<N> {
        LaneMask(std::array::from_fn(|i| {
            0u64.wrapping_sub(f(self.0[i], o.0[i]) as u64)
        }))
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for Lanes<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                self.map2(o, |a, b| a $op b)
            }
        }
    };
}
lane_op!(Add, add, +);
lane_op!(Sub, sub, -);
lane_op!(Mul, mul, *);
lane_op!(Div, div, /);

impl<const N: usize> BitAnd for LaneMask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        LaneMask(std::array::from_fn(|i| self.0[i] & o.0[i]))
    }
}
impl<const N: usize> BitOr for LaneMask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        LaneMask(std::array::from_fn(|i| self.0[i] | o.0[i]))
    }
}
impl<const N: usize> Not for LaneMask<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        LaneMask(std::array::from_fn(|i| !self.0[i]))
    }
}

impl<const N: usize> Real for Lanes<N> {
    type Mask = LaneMask<N>;
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Lanes([v; N])
    }
    #[inline(always)]
    fn gt(self, o: Self) -> LaneMask<N> {
        self.cmp(o, |a, b| a > b)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> LaneMask<N> {
        self.cmp(o, |a, b| a < b)
    }
    #[inline(always)]
    fn le(self, o: Self) -> LaneMask<N> {
        self.cmp(o, |a, b| a <= b)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Lanes(self.0.map(f64::abs))
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        self.map2(sign, f64::copysign)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        self.map2(o, f64::max)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        self.map2(o, f64::min)
    }
    #[inline(always)]
    fn select(m: LaneMask<N>, t: Self, f: Self) -> Self {
        Lanes(std::array::from_fn(|i| {
            f64::from_bits((t.0[i].to_bits() & m.0[i]) | (f.0[i].to_bits() & !m.0[i]))
        }))
    }
    #[inline(always)]
    fn any(m: LaneMask<N>) -> bool {
        m.0.iter().fold(0, |a, &b| a | b) != 0
    }
}

impl<const N: usize> LaneMask<N> {
    fn from_fn(f: impl Fn(usize) -> bool) -> Self {
        LaneMask(std::array::from_fn(|i| 0u64.wrapping_sub(f(i) as u64)))
    }
    fn get(&self, i: usize) -> bool {
        self.0[i] != 0
    }
}

/// Simulates every job (parameters, actuator), the results in job order. Each result is
/// bit-identical to [`simulate`] with the same arguments (see the module documentation);
/// jobs of different kinds are grouped, each group integrated [`LANES`] at a time. A run
/// with a trace is simulated alone ([`simulate`]): a trace records every step.
pub fn simulate_batch(
    jobs: &[(&ImpactParams, Actuator)],
    options: RunOptions,
) -> Vec<Result<ImpactResult, ImpactError>> {
    simulate_lanes::<LANES>(jobs, options)
}

/// [`simulate_batch`] with `N` lanes per vector instead of [`LANES`] (the results are the
/// same whatever `N`; the benchmarks compare lane counts with it).
pub fn simulate_lanes<const N: usize>(
    jobs: &[(&ImpactParams, Actuator)],
    options: RunOptions,
) -> Vec<Result<ImpactResult, ImpactError>> {
    if options.record_trace {
        return jobs.iter().map(|&(p, a)| simulate(p, a, options)).collect();
    }
    // The kind fixes the code of the step: pneumatic, free body, contact damping.
    let kind = |&(p, a): &(&ImpactParams, Actuator)| {
        let damping = match p.contact.damping {
            hpea_contact::ContactDamping::None => 0u8,
            hpea_contact::ContactDamping::Linear { .. } => 1,
            hpea_contact::ContactDamping::HuntCrossley { .. } => 2,
        };
        (a.is_pneumatic(), p.contact.body_mass_kg.is_some(), damping)
    };
    let mut results: Vec<Option<Result<ImpactResult, ImpactError>>> =
        (0..jobs.len()).map(|_| None).collect();
    let mut kinds: Vec<_> = jobs.iter().map(kind).collect();
    kinds.sort_unstable();
    kinds.dedup();
    for k in kinds {
        let group: Vec<usize> = (0..jobs.len()).filter(|&i| kind(&jobs[i]) == k).collect();
        let (pneumatic, free, _) = k;
        let mut lanes = LaneRuns::<N>::new(jobs, &group, options);
        while lanes.refill(&mut results) {
            match (pneumatic, free) {
                (true, false) => lanes.segment::<true, false>(),
                (false, false) => lanes.segment::<false, false>(),
                (true, true) => lanes.segment::<true, true>(),
                (false, true) => lanes.segment::<false, true>(),
            }
            lanes.after_segment(&mut results);
        }
    }
    results
        .into_iter()
        .map(|r| r.expect("every job has a result"))
        .collect()
}

/// One lane's run and the end of the segment it is in.
struct Slot<'a> {
    job: usize,
    run: Run<'a>,
    end: u64,
}

/// The runs in the lanes, and the queue that refills them.
struct LaneRuns<'a, 'j, const N: usize> {
    jobs: &'j [(&'a ImpactParams, Actuator)],
    queue: std::slice::Iter<'j, usize>,
    options: RunOptions,
    slots: [Option<Slot<'a>>; N],
    /// The lanes' force-law parameters, rebuilt when a lane is refilled.
    forces: Forces<Lanes<N>>,
    forces_stale: bool,
    /// The steps of the current segment (the same for every lane).
    steps: u64,
}

impl<'a, 'j, const N: usize> LaneRuns<'a, 'j, N> {
    fn new(
        jobs: &'j [(&'a ImpactParams, Actuator)],
        group: &'j [usize],
        options: RunOptions,
    ) -> Self {
        let z = Lanes([0.0; N]);
        LaneRuns {
            jobs,
            queue: group.iter(),
            options,
            slots: std::array::from_fn(|_| None),
            forces: Forces {
                contact: ContactLaw {
                    series_stiffness_n_per_m: z,
                    damping: DampingLaw::None,
                },
                inv_m_body: z,
                inv_m_arm: z,
                inv_m_piston: z,
                k_air: z,
                f_k: z,
                f_s: z,
                k_v: z,
                band: z,
            },
            forces_stale: true,
            steps: 0,
        }
    }

    /// Fills every empty lane from the queue (runs that fail or end at their first event
    /// give their result at once); false when no lane has work left.
    fn refill(&mut self, results: &mut [Option<Result<ImpactResult, ImpactError>>]) -> bool {
        for i in 0..N {
            while self.slots[i].is_none() {
                let Some(&job) = self.queue.next() else { break };
                let (p, a) = self.jobs[job];
                match Run::new(p, a, self.options) {
                    Err(e) => results[job] = Some(Err(e)),
                    Ok(run) => {
                        self.slots[i] = start(job, run, results);
                        self.forces_stale = true;
                    }
                }
            }
        }
        self.slots.iter().any(Option::is_some)
    }

    /// Integrates the lanes over the shortest remaining segment.
    fn segment<const PNEUMATIC: bool, const FREE: bool>(&mut self) {
        if self.forces_stale {
            self.forces = self.gather_forces();
            self.forces_stale = false;
        }
        let steps = self
            .slots
            .iter()
            .flatten()
            .map(|s| s.end - s.run.n)
            .min()
            .unwrap_or(0);
        self.steps = steps;
        let slots = &self.slots;
        let lane = |f: fn(&Slot<'a>) -> f64| gather(slots, f);
        let mut st = State {
            x_r: lane(|s| s.run.st.x_r),
            v_r: lane(|s| s.run.st.v_r),
            x_p: lane(|s| s.run.st.x_p),
            v_p: lane(|s| s.run.st.v_p),
            x_h: lane(|s| s.run.st.x_h),
            v_h: lane(|s| s.run.st.v_h),
            ev: Eval {
                a_r: lane(|s| s.run.st.ev.a_r),
                a_p: lane(|s| s.run.st.ev.a_p),
                a_h: lane(|s| s.run.st.ev.a_h),
                f_i: lane(|s| s.run.st.ev.f_i),
                f_f: lane(|s| s.run.st.ev.f_f),
            },
        };
        let mask =
            |f: fn(&Slot<'a>) -> bool| LaneMask::<N>::from_fn(|i| slots[i].as_ref().is_some_and(f));
        let mut obs = Observer {
            peak: lane(|s| s.run.obs.peak),
            n_peak: lane(|s| s.run.obs.n_peak),
            first_peak: lane(|s| s.run.obs.first_peak),
            n_first_peak: lane(|s| s.run.obs.n_first_peak),
            in_contact: mask(|s| s.run.obs.in_contact),
            lost: mask(|s| s.run.obs.lost),
            lost_time: lane(|s| s.run.obs.lost_time),
            contacts: lane(|s| s.run.obs.contacts),
            after_stop: mask(|s| s.run.obs.after_stop),
            peak_after_stop: lane(|s| s.run.obs.peak_after_stop),
            run_min: lane(|s| s.run.obs.run_min),
            run_max: lane(|s| s.run.obs.run_max),
        };
        let held = (lane(|s| s.run.f_act), lane(|s| s.run.f_m));
        let n0 = lane(|s| s.run.n as f64);
        let dt = lane(|s| s.run.dt);
        lane_segment::<N, PNEUMATIC, FREE>(&self.forces, &mut st, &mut obs, held, n0, steps, dt);
        for (i, slot) in self.slots.iter_mut().enumerate() {
            let Some(s) = slot else { continue };
            let (r, o) = (&mut s.run.st, &mut s.run.obs);
            *r = State {
                x_r: st.x_r.0[i],
                v_r: st.v_r.0[i],
                x_p: st.x_p.0[i],
                v_p: st.v_p.0[i],
                x_h: st.x_h.0[i],
                v_h: st.v_h.0[i],
                ev: Eval {
                    a_r: st.ev.a_r.0[i],
                    a_p: st.ev.a_p.0[i],
                    a_h: st.ev.a_h.0[i],
                    f_i: st.ev.f_i.0[i],
                    f_f: st.ev.f_f.0[i],
                },
            };
            *o = Observer {
                peak: obs.peak.0[i],
                n_peak: obs.n_peak.0[i],
                first_peak: obs.first_peak.0[i],
                n_first_peak: obs.n_first_peak.0[i],
                in_contact: obs.in_contact.get(i),
                lost: obs.lost.get(i),
                lost_time: obs.lost_time.0[i],
                contacts: obs.contacts.0[i],
                after_stop: obs.after_stop.get(i),
                peak_after_stop: obs.peak_after_stop.0[i],
                run_min: obs.run_min.0[i],
                run_max: obs.run_max.0[i],
            };
        }
    }

    /// Moves every lane on by the segment's steps; a lane at the end of its segment handles
    /// its events, and a lane whose run has ended gives its result and is emptied.
    fn after_segment(&mut self, results: &mut [Option<Result<ImpactResult, ImpactError>>]) {
        for slot in self.slots.iter_mut() {
            let Some(s) = slot.take() else { continue };
            let Slot { job, mut run, end } = s;
            let n = run.n + self.steps;
            if n < end {
                run.n = n;
                *slot = Some(Slot { job, run, end });
            } else {
                run.advance(end);
                *slot = start(job, run, results);
            }
        }
    }

    /// The lanes' force-law parameters (empty lanes: zeros). Every run of a group has the
    /// same damping kind.
    fn gather_forces(&self) -> Forces<Lanes<N>> {
        let lane = |f: fn(&Forces<f64>) -> f64| {
            Lanes::<N>(std::array::from_fn(|i| {
                self.slots[i].as_ref().map_or(0.0, |s| f(&s.run.forces))
            }))
        };
        let kind = self
            .slots
            .iter()
            .flatten()
            .next()
            .map_or(DampingLaw::None, |s| s.run.forces.contact.damping);
        let coefficient = |f: &Forces<f64>| match f.contact.damping {
            DampingLaw::None => 0.0,
            DampingLaw::Linear(c) | DampingLaw::HuntCrossley(c) => c,
        };
        let damping = match kind {
            DampingLaw::None => DampingLaw::None,
            DampingLaw::Linear(_) => DampingLaw::Linear(lane(coefficient)),
            DampingLaw::HuntCrossley(_) => DampingLaw::HuntCrossley(lane(coefficient)),
        };
        Forces {
            contact: ContactLaw {
                series_stiffness_n_per_m: lane(|f| f.contact.series_stiffness_n_per_m),
                damping,
            },
            inv_m_body: lane(|f| f.inv_m_body),
            inv_m_arm: lane(|f| f.inv_m_arm),
            inv_m_piston: lane(|f| f.inv_m_piston),
            k_air: lane(|f| f.k_air),
            f_k: lane(|f| f.f_k),
            f_s: lane(|f| f.f_s),
            k_v: lane(|f| f.k_v),
            band: lane(|f| f.band),
        }
    }
}

/// One number per lane (empty lanes: zero).
#[inline(always)]
fn gather<'a, const N: usize>(slots: &[Option<Slot<'a>>; N], f: fn(&Slot<'a>) -> f64) -> Lanes<N> {
    Lanes(std::array::from_fn(|i| slots[i].as_ref().map_or(0.0, f)))
}

/// The run's events at its current step: the slot with the segment it asks for, or its
/// result when it has ended (then `None`).
fn start<'a>(
    job: usize,
    mut run: Run<'a>,
    results: &mut [Option<Result<ImpactResult, ImpactError>>],
) -> Option<Slot<'a>> {
    match run.events() {
        Ok(Some(end)) => Some(Slot { job, run, end }),
        Ok(None) => {
            results[job] = Some(run.finish());
            None
        }
        Err(e) => {
            results[job] = Some(Err(e));
            None
        }
    }
}

/// The lane segment, out of line; on x86-64 the AVX2 build of the same code when the
/// processor has it (the same IEEE operations, wider registers).
#[inline(never)]
fn lane_segment<const N: usize, const PNEUMATIC: bool, const FREE: bool>(
    forces: &Forces<Lanes<N>>,
    st: &mut State<Lanes<N>>,
    obs: &mut Observer<Lanes<N>>,
    held: (Lanes<N>, Lanes<N>),
    n0: Lanes<N>,
    steps: u64,
    dt: Lanes<N>,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked just above).
            unsafe {
                lane_segment_avx2::<N, PNEUMATIC, FREE>(forces, st, obs, held, n0, steps, dt)
            };
            return;
        }
    }
    forces.segment::<PNEUMATIC, FREE>(st, obs, held, n0, steps, dt);
}

/// [`Forces::segment`] compiled for AVX2.
///
/// # Safety
/// Only on a processor with AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn lane_segment_avx2<const N: usize, const PNEUMATIC: bool, const FREE: bool>(
    forces: &Forces<Lanes<N>>,
    st: &mut State<Lanes<N>>,
    obs: &mut Observer<Lanes<N>>,
    held: (Lanes<N>, Lanes<N>),
    n0: Lanes<N>,
    steps: u64,
    dt: Lanes<N>,
) {
    forces.segment::<PNEUMATIC, FREE>(st, obs, held, n0, steps, dt);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{AfterStop, ProtectiveStopParams};
    use crate::settle::Observation;
    use hpea_contact::ContactDamping;
    use proptest::prelude::*;

    /// A random impact: actuator, speed, contact point, payload, body region (stiffness,
    /// free body or not), contact damping, protective stop, observation.
    fn job() -> impl Strategy<Value = (ImpactParams, Actuator)> {
        (
            (0usize..3, 0.0f64..1.3, 0.3f64..0.9, 0.0f64..3.0),
            (
                5e3f64..2e5,
                0u8..3,
                0.0f64..400.0,
                prop::option::of(1.0f64..40.0),
            ),
            (0u8..5, 10.0f64..150.0, 0u8..3),
            (any::<bool>(), 0.05f64..0.6, any::<bool>()),
        )
            .prop_map(
                |(
                    (a, v, d, payload),
                    (k_h, damping, c, body),
                    (stop, thr, after),
                    (settled, obs_s, ctrl),
                )| {
                    let mut p = ImpactParams::paper();
                    p.simulation.speed_m_per_s = v;
                    p.simulation.contact_distance_m = d;
                    p.payload.mass_kg = payload;
                    p.contact.body_stiffness_n_per_m = k_h;
                    p.contact.body_mass_kg = body;
                    p.contact.damping = match damping {
                        0 => ContactDamping::None,
                        1 => ContactDamping::Linear {
                            coefficient_n_s_per_m: c,
                        },
                        _ => ContactDamping::HuntCrossley {
                            alpha_s_per_m: c / 400.0,
                        },
                    };
                    p.stop = match stop {
                        0 | 1 => None,
                        2 => Some(ProtectiveStopParams {
                            after: [AfterStop::Track, AfterStop::Hold, AfterStop::Vent]
                                [after as usize],
                            ..ProtectiveStopParams::force(thr)
                        }),
                        3 => Some(ProtectiveStopParams {
                            after: [AfterStop::Track, AfterStop::Hold, AfterStop::Vent]
                                [after as usize],
                            ..ProtectiveStopParams::position_error(thr * 1e-4)
                        }),
                        // The momentum observer (issue 14), 0.5-7.5 N m.
                        _ => Some(ProtectiveStopParams {
                            after: [AfterStop::Track, AfterStop::Hold, AfterStop::Vent]
                                [after as usize],
                            ..ProtectiveStopParams::momentum_observer(thr * 0.05)
                        }),
                    };
                    p.simulation.controllers_enabled = ctrl || stop == 0;
                    if settled {
                        p.simulation.observation = Observation::Settled;
                        p.simulation.settling.max_observation_s = obs_s;
                    } else {
                        p.simulation.observation = Observation::Window;
                        p.simulation.window_s = obs_s;
                    }
                    (p, Actuator::ALL[a])
                },
            )
    }

    /// Bit for bit: `{:?}` prints every `f64` exactly (shortest round trip, the sign of
    /// zero included), and every field of the result and of an error.
    fn bits<T: std::fmt::Debug>(r: &T) -> String {
        format!("{r:?}")
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn every_lane_is_bit_identical_to_the_scalar_run(jobs in prop::collection::vec(job(), 1..20)) {
            let refs: Vec<(&ImpactParams, Actuator)> = jobs.iter().map(|(p, a)| (p, *a)).collect();
            let batch = simulate_batch(&refs, RunOptions::default());
            prop_assert_eq!(batch.len(), jobs.len());
            for ((p, a), b) in jobs.iter().zip(&batch) {
                let s = simulate(p, *a, RunOptions::default());
                prop_assert_eq!(bits(&s), bits(b));
            }
        }
    }

    #[test]
    fn the_paper_impacts_and_a_bad_parameter_in_one_batch() {
        let paper = ImpactParams::paper();
        let mut bad = ImpactParams::paper();
        bad.simulation.dt_s = -1.0;
        let mut jobs: Vec<(&ImpactParams, Actuator)> =
            Actuator::ALL.iter().map(|&a| (&paper, a)).collect();
        jobs.insert(1, (&bad, Actuator::Electric));
        let batch = simulate_batch(&jobs, RunOptions::default());
        assert!(matches!(batch[1], Err(ImpactError::InvalidParameter(_))));
        for (&(p, a), b) in jobs.iter().zip(&batch) {
            assert_eq!(bits(&simulate(p, a, RunOptions::default())), bits(b));
        }
        // The electric paper impact: the figure the scalar tests pin (63.1 N).
        let r = batch[0].as_ref().unwrap();
        assert!(r.settled && (r.peak_force_n - 63.1).abs() < 0.1);
    }

    #[test]
    fn a_lane_of_each_kind_computes_what_f64_computes() {
        let a = Lanes([1.5, -0.0, f64::NAN, 3.0]);
        let b = Lanes([0.5, 0.0, 1.0, f64::NAN]);
        for (i, (x, y)) in a.0.iter().zip(b.0).enumerate() {
            let m = a.max(b).0[i];
            assert_eq!(m.to_bits(), x.max(y).to_bits());
            assert_eq!(a.min(b).0[i].to_bits(), x.min(y).to_bits());
            assert_eq!(a.copysign(b).0[i].to_bits(), x.copysign(y).to_bits());
            assert_eq!(a.gt(b).get(i), *x > y);
            assert_eq!(a.le(b).get(i), *x <= y);
            let s = Lanes::select(a.lt(b), a, b).0[i];
            assert_eq!(s.to_bits(), if *x < y { *x } else { y }.to_bits());
        }
    }
}
