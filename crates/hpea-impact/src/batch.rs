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
//! segment is also compiled for AVX2 and chosen at run time when the processor has it: for
//! 4, 8 and 16 lanes it then runs on AVX registers (`crate::avx2`: the same step, the same
//! IEEE operations, one instruction per register and operation, four lanes per register).
//!
//! # The bookkeeping per chunk
//! The lanes integrate 64 steps keeping each step's penetration and contact force, then do
//! the contact bookkeeping of the chunk (`Observer::observe_chunk` in `crate::sim`): a chunk in which no
//! lane makes or loses contact is booked by its largest force, the step of its first
//! occurrence and its smallest force; any other chunk step by step. Either way the result
//! of observing every step (a property test holds the two equal).

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Not, Sub};

use hpea_contact::real::{ContactLaw, DampingLaw, Real};
use hpea_contact::ContactDamping;

use crate::error::ImpactError;
use crate::model::Actuator;
use crate::params::ImpactParams;
use crate::sim::{
    penetration, simulate, Eval, Forces, ImpactResult, Observer, Run, RunOptions, State,
};

/// How many impacts one lane vector integrates in lockstep.
pub const LANES: usize = 8;

/// `N` real numbers side by side; every operation is the `f64` operation per lane.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(C, align(32))]
pub struct Lanes<const N: usize>(pub [f64; N]);

/// One truth value per lane: all bits set (true) or clear (false).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(C, align(32))]
pub struct LaneMask<const N: usize>(pub [u64; N]);

// Every lane-wise operation is a plain loop over the lanes (not `std::array::from_fn`,
// which LLVM does not always inline into the AVX2 segment, and then spills the state).
#[allow(clippy::needless_range_loop)]
impl<const N: usize> Lanes<N> {
    #[inline(always)]
    fn map1(self, f: impl Fn(f64) -> f64) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f(self.0[i]);
        }
        Lanes(r)
    }
    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f(self.0[i], o.0[i]);
        }
        Lanes(r)
    }
    #[inline(always)]
    fn cmp(self, o: Self, f: impl Fn(f64, f64) -> bool) -> LaneMask<N> {
        let mut r = [0u64; N];
        for i in 0..N {
            r[i] = (f(self.0[i], o.0[i]) as u64).wrapping_neg();
        }
        LaneMask(r)
    }
}

#[allow(clippy::needless_range_loop)]
impl<const N: usize> LaneMask<N> {
    #[inline(always)]
    fn map2(self, o: Self, f: impl Fn(u64, u64) -> u64) -> Self {
        let mut r = [0u64; N];
        for i in 0..N {
            r[i] = f(self.0[i], o.0[i]);
        }
        LaneMask(r)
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
        self.map2(o, |a, b| a & b)
    }
}
impl<const N: usize> BitOr for LaneMask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        self.map2(o, |a, b| a | b)
    }
}
impl<const N: usize> Not for LaneMask<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        self.map2(self, |a, _| !a)
    }
}

#[allow(clippy::needless_range_loop)]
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
        self.map1(f64::abs)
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
    /// Lane-wise `if a > b { a } else { b }`, which LLVM emits as `maxpd` (the default
    /// through `select` it does not always).
    #[inline(always)]
    fn max_ordered(self, o: Self) -> Self {
        self.map2(o, |a, b| if a > b { a } else { b })
    }
    #[inline(always)]
    fn min_ordered(self, o: Self) -> Self {
        self.map2(o, |a, b| if a < b { a } else { b })
    }
    #[inline(always)]
    fn select(m: LaneMask<N>, t: Self, f: Self) -> Self {
        let mut r = [0.0; N];
        for i in 0..N {
            r[i] = f64::from_bits((t.0[i].to_bits() & m.0[i]) | (f.0[i].to_bits() & !m.0[i]));
        }
        Lanes(r)
    }
    #[inline(always)]
    fn any(m: LaneMask<N>) -> bool {
        let mut acc = 0;
        for i in 0..N {
            acc |= m.0[i];
        }
        acc != 0
    }
}

#[cfg(test)]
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
            ContactDamping::None => 0u8,
            ContactDamping::Linear { .. } => 1,
            ContactDamping::HuntCrossley { .. } => 2,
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

/// The force law of an empty lane: zeros (no force, no acceleration).
const ZERO_FORCES: Forces<f64> = Forces {
    contact: ContactLaw::ZERO,
    inv_m_body: 0.0,
    inv_m_arm: 0.0,
    inv_m_piston: 0.0,
    k_air: 0.0,
    f_k: 0.0,
    f_s: 0.0,
    k_v: 0.0,
    band: 0.0,
};

/// One lane's run and the end of the segment it is in.
struct Slot<'a> {
    job: usize,
    run: Run<'a>,
    /// The lane's current step (the run's own `n` is updated at its events).
    n: u64,
    end: u64,
}

/// The runs in the lanes, the queue that refills them, and the lanes' state between the
/// runs' events: a lane is copied out to its run for the run's events (its state and what
/// the events read of its bookkeeping) and back after them (what the events may change),
/// and only then ([`LaneRuns::unload_for_events`], [`LaneRuns::load_after_events`]; the
/// rest of the bookkeeping at the run's end, [`LaneRuns::unload_result`]).
struct LaneRuns<'a, 'j, const N: usize> {
    jobs: &'j [(&'a ImpactParams, Actuator)],
    queue: std::slice::Iter<'j, usize>,
    options: RunOptions,
    slots: [Option<Slot<'a>>; N],
    /// The lanes' force-law parameters (empty lanes: zeros).
    forces: Forces<Lanes<N>>,
    st: State<Lanes<N>>,
    obs: Observer<Lanes<N>>,
    /// The held actuator forces `F_act`, `F_m`.
    held: (Lanes<N>, Lanes<N>),
    /// The lanes' step numbers, as numbers, and steps.
    n: Lanes<N>,
    dt: Lanes<N>,
    /// The steps of the current segment (the same for every lane).
    steps: u64,
    /// The penetrations and contact forces of a chunk of steps (kept between segments, so
    /// that a segment does not clear them: every entry read is written first).
    chunk: Box<Chunk<Lanes<N>>>,
}

/// The penetrations and the contact forces after each step of a chunk
/// ([`segment_in_chunks`]).
#[repr(C)]
pub(crate) struct Chunk<T> {
    pen: [T; CHUNK],
    f_i: [T; CHUNK],
}

/// Lane `i` of every field of a [`State`]: `$f(lanes.field, run.field)` per field.
macro_rules! each_state_field {
    ($lanes:expr, $run:expr, $f:expr) => {{
        let (l, r, f) = ($lanes, $run, $f);
        each_named_field!(&mut *l, &mut *r, f, (); [x_r, v_r, x_p, v_p, x_h, v_h]; []);
        each_eval_field!(&mut l.ev, &mut r.ev, f);
    }};
}

/// `$f(lanes.field, run.field)` for each number named, `$m` for each flag (`()` when none
/// is named).
macro_rules! each_named_field {
    ($lanes:expr, $run:expr, $f:expr, $m:expr; [$($num:ident),*]; [$($flag:ident),*]) => {{
        let (l, r, f, m) = ($lanes, $run, $f, $m);
        let _ = &m; // `()` when no flag is named
        $(f(&mut l.$num, &mut r.$num);)*
        $(m(&mut l.$flag, &mut r.$flag);)*
    }};
}

/// Lane `i` of the numbers and flags of an [`Observer`] that a run's events read or write
/// (`Run::events`: the peak for the settling band, the contact flag, and what
/// [`each_event_written_observer_field`] names): `$f` per number, `$m` per flag.
macro_rules! each_event_observer_field {
    ($lanes:expr, $run:expr, $f:expr, $m:expr) => {{
        let (l, r, f, m) = ($lanes, $run, $f, $m);
        each_named_field!(&mut *l, &mut *r, f, m; [peak]; [in_contact]);
        each_event_written_observer_field!(&mut *l, &mut *r, f, m);
    }};
}

/// Lane `i` of the numbers and flags of an [`Observer`] that a run's events may write
/// (`Run::events`: the force extremes of the settling test, the stop's flag and peak; only
/// these come back into the lane after the events): `$f` per number, `$m` per flag.
macro_rules! each_event_written_observer_field {
    ($lanes:expr, $run:expr, $f:expr, $m:expr) => {
        each_named_field!($lanes, $run, $f, $m;
            [peak_after_stop, run_min, run_max]; [after_stop])
    };
}

/// Lane `i` of the other numbers and flags of an [`Observer`], which only the result reads
/// (`Run::finish`): `$f` per number, `$m` per flag.
macro_rules! each_result_observer_field {
    ($lanes:expr, $run:expr, $f:expr, $m:expr) => {
        each_named_field!($lanes, $run, $f, $m;
            [n_peak, first_peak, n_first_peak, lost_time, contacts]; [lost])
    };
}

/// Lane `i` of the fields of a [`State`] that a run's events may change (the accelerations
/// and forces, recomputed when a held force changes; positions and velocities only read):
/// `$f(lanes.field, run.field)` per field.
macro_rules! each_eval_field {
    ($lanes:expr, $run:expr, $f:expr) => {
        each_named_field!($lanes, $run, $f, (); [a_r, a_p, a_h, f_i, f_f]; [])
    };
}

impl<'a, 'j, const N: usize> LaneRuns<'a, 'j, N> {
    fn new(
        jobs: &'j [(&'a ImpactParams, Actuator)],
        group: &'j [usize],
        options: RunOptions,
    ) -> Self {
        let z = Lanes([0.0; N]);
        let no = LaneMask([0; N]);
        // The group's damping kind, with zero coefficients.
        let damping =
            group
                .first()
                .map_or(DampingLaw::None, |&j| match jobs[j].0.contact.damping {
                    ContactDamping::None => DampingLaw::None,
                    ContactDamping::Linear { .. } => DampingLaw::Linear(z),
                    ContactDamping::HuntCrossley { .. } => DampingLaw::HuntCrossley(z),
                });
        LaneRuns {
            jobs,
            queue: group.iter(),
            options,
            slots: std::array::from_fn(|_| None),
            forces: Forces {
                contact: ContactLaw::uniform(z, damping),
                inv_m_body: z,
                inv_m_arm: z,
                inv_m_piston: z,
                k_air: z,
                f_k: z,
                f_s: z,
                k_v: z,
                band: z,
            },
            st: State {
                x_r: z,
                v_r: z,
                x_p: z,
                v_p: z,
                x_h: z,
                v_h: z,
                ev: Eval {
                    a_r: z,
                    a_p: z,
                    a_h: z,
                    f_i: z,
                    f_f: z,
                },
            },
            obs: Observer {
                peak: z,
                n_peak: z,
                first_peak: z,
                n_first_peak: z,
                in_contact: no,
                lost: no,
                lost_time: z,
                contacts: z,
                after_stop: no,
                peak_after_stop: z,
                run_min: z,
                run_max: z,
            },
            held: (z, z),
            n: z,
            dt: z,
            steps: 0,
            chunk: Box::new(Chunk {
                pen: [z; CHUNK],
                f_i: [z; CHUNK],
            }),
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
                        if self.slots[i].is_some() {
                            self.load_forces(i);
                            self.load(i);
                        }
                    }
                }
            }
        }
        self.slots.iter().any(Option::is_some)
    }

    /// Lane `i`'s force-law parameters and step from its run (zeros for an empty lane).
    fn load_forces(&mut self, i: usize) {
        let (f, dt) = match &self.slots[i] {
            Some(s) => (s.run.forces, s.run.dt),
            None => (ZERO_FORCES, 0.0),
        };
        let l = &mut self.forces;
        for (lane, x) in l.contact.springs_mut().into_iter().zip(f.contact.springs()) {
            lane.0[i] = x;
        }
        match (&mut l.contact.damping, f.contact.damping) {
            (DampingLaw::Linear(c), DampingLaw::Linear(x))
            | (DampingLaw::HuntCrossley(c), DampingLaw::HuntCrossley(x)) => c.0[i] = x,
            (DampingLaw::None, DampingLaw::None) => {}
            // Only an empty lane (zeros, no damping) differs from its group's kind.
            (DampingLaw::Linear(c) | DampingLaw::HuntCrossley(c), DampingLaw::None) => c.0[i] = 0.0,
            _ => unreachable!("every run of a group has the group's damping kind"),
        }
        for (lane, x) in [
            (&mut l.inv_m_body, f.inv_m_body),
            (&mut l.inv_m_arm, f.inv_m_arm),
            (&mut l.inv_m_piston, f.inv_m_piston),
            (&mut l.k_air, f.k_air),
            (&mut l.f_k, f.f_k),
            (&mut l.f_s, f.f_s),
            (&mut l.k_v, f.k_v),
            (&mut l.band, f.band),
        ] {
            lane.0[i] = x;
        }
        self.dt.0[i] = dt;
    }

    /// Lane `i` from its run, all of it: a new run, or an empty lane (zeros, out of
    /// contact).
    fn load(&mut self, i: usize) {
        let (mut st, mut obs, held, n) = match &self.slots[i] {
            Some(s) => (s.run.st, s.run.obs, (s.run.f_act, s.run.f_m), s.n as f64),
            None => (State::default(), Observer::default(), (0.0, 0.0), 0.0),
        };
        let to_lane = |l: &mut Lanes<N>, r: &mut f64| l.0[i] = *r;
        let flag_to_lane =
            |l: &mut LaneMask<N>, r: &mut bool| l.0[i] = 0u64.wrapping_sub(*r as u64);
        each_state_field!(&mut self.st, &mut st, to_lane);
        each_event_observer_field!(&mut self.obs, &mut obs, to_lane, flag_to_lane);
        each_result_observer_field!(&mut self.obs, &mut obs, to_lane, flag_to_lane);
        self.held.0 .0[i] = held.0;
        self.held.1 .0[i] = held.1;
        self.n.0[i] = n;
    }

    /// Lane `i` from its run after the run's events: only what the events may change (the
    /// accelerations and forces, the settling test's force extremes, the stop's flag and
    /// peak, the held forces, the step); the rest is the lane's already.
    fn load_after_events(&mut self, i: usize) {
        let Some(s) = self.slots[i].as_mut() else {
            return;
        };
        let to_lane = |l: &mut Lanes<N>, r: &mut f64| l.0[i] = *r;
        let flag_to_lane =
            |l: &mut LaneMask<N>, r: &mut bool| l.0[i] = 0u64.wrapping_sub(*r as u64);
        each_eval_field!(&mut self.st.ev, &mut s.run.st.ev, to_lane);
        each_event_written_observer_field!(&mut self.obs, &mut s.run.obs, to_lane, flag_to_lane);
        self.held.0 .0[i] = s.run.f_act;
        self.held.1 .0[i] = s.run.f_m;
        self.n.0[i] = s.n as f64;
    }

    /// Lane `i` into its run, for the run's events: its state and what the events read of
    /// its bookkeeping ([`LaneRuns::unload_result`] adds the rest, for the result).
    fn unload_for_events(&mut self, i: usize) {
        let Some(s) = self.slots[i].as_mut() else {
            return;
        };
        let from_lane = |l: &mut Lanes<N>, r: &mut f64| *r = l.0[i];
        let flag_from_lane = |l: &mut LaneMask<N>, r: &mut bool| *r = l.0[i] != 0;
        each_state_field!(&mut self.st, &mut s.run.st, from_lane);
        each_event_observer_field!(&mut self.obs, &mut s.run.obs, from_lane, flag_from_lane);
    }

    /// The rest of lane `i`'s bookkeeping into its run, for the run's result.
    fn unload_result(&mut self, i: usize) {
        let Some(s) = self.slots[i].as_mut() else {
            return;
        };
        let from_lane = |l: &mut Lanes<N>, r: &mut f64| *r = l.0[i];
        let flag_from_lane = |l: &mut LaneMask<N>, r: &mut bool| *r = l.0[i] != 0;
        each_result_observer_field!(&mut self.obs, &mut s.run.obs, from_lane, flag_from_lane);
    }

    /// Integrates the lanes over the shortest remaining segment.
    fn segment<const PNEUMATIC: bool, const FREE: bool>(&mut self) {
        let steps = self
            .slots
            .iter()
            .flatten()
            .map(|s| s.end - s.n)
            .min()
            .unwrap_or(0);
        self.steps = steps;
        lane_segment::<N, PNEUMATIC, FREE>(
            &self.forces,
            &mut self.st,
            &mut self.obs,
            self.held,
            self.n,
            steps,
            self.dt,
            &mut self.chunk,
        );
        self.n = self.n + Lanes::splat(steps as f64);
    }

    /// Moves every lane on by the segment's steps; a lane at the end of its segment handles
    /// its events (copied out to its run and back), and a lane whose run has ended gives
    /// its result and is emptied.
    fn after_segment(&mut self, results: &mut [Option<Result<ImpactResult, ImpactError>>]) {
        for i in 0..N {
            let Some(s) = self.slots[i].as_mut() else {
                continue;
            };
            s.n += self.steps;
            if s.n < s.end {
                continue;
            }
            let end = s.end;
            self.unload_for_events(i);
            // The run's events in place (a run is large: not moved out and back).
            let s = self.slots[i].as_mut().expect("the lane has a run");
            s.run.advance(end);
            let next = s.run.events();
            match next {
                Ok(Some(end)) => {
                    s.n = s.run.n;
                    s.end = end;
                    self.load_after_events(i);
                }
                Ok(None) | Err(_) => {
                    self.unload_result(i);
                    let Some(Slot { job, run, .. }) = self.slots[i].take() else {
                        continue;
                    };
                    results[job] = Some(next.and_then(|_| run.finish()));
                    self.load_forces(i);
                    self.load(i);
                }
            }
        }
    }
}

/// The run's events at its current step: the slot with the segment it asks for, or its
/// result when it has ended (then `None`).
fn start<'a>(
    job: usize,
    mut run: Run<'a>,
    results: &mut [Option<Result<ImpactResult, ImpactError>>],
) -> Option<Slot<'a>> {
    match run.events() {
        Ok(Some(end)) => Some(Slot {
            job,
            n: run.n,
            run,
            end,
        }),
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

/// How many steps the lanes integrate before they do the contact bookkeeping of them
/// ([`Observer::observe_chunk`]): the forces and penetrations of a chunk are kept
/// (`2 CHUNK N` numbers, 16 KiB for 16 lanes).
const CHUNK: usize = 64;

/// [`Forces::segment`] for lanes: the same steps ([`Forces::step`]), with the contact
/// bookkeeping done per chunk of steps from the forces and penetrations kept
/// ([`Observer::observe_chunk`], the same result), so that the loop of steps carries only
/// the state.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn segment_in_chunks<T: Real, const PNEUMATIC: bool, const FREE: bool>(
    forces: &Forces<T>,
    st: &mut State<T>,
    obs: &mut Observer<T>,
    held: (T, T),
    n0: T,
    steps: u64,
    dt: T,
    chunk: &mut Chunk<T>,
) {
    // The damping kind is the group's, the same at every step: each kind its own loop, in
    // which the contact law's `match` on it is known (LLVM does not unswitch it itself).
    let mut f = *forces;
    let run = |f: &Forces<T>, st, obs, chunk| {
        steps_in_chunks::<T, PNEUMATIC, FREE>(f, st, obs, held, n0, steps, dt, chunk)
    };
    match forces.contact.damping {
        DampingLaw::None => {
            f.contact.damping = DampingLaw::None;
            run(&f, st, obs, chunk)
        }
        DampingLaw::Linear(c) => {
            f.contact.damping = DampingLaw::Linear(c);
            run(&f, st, obs, chunk)
        }
        DampingLaw::HuntCrossley(alpha) => {
            f.contact.damping = DampingLaw::HuntCrossley(alpha);
            run(&f, st, obs, chunk)
        }
    }
}

/// [`segment_in_chunks`] with the damping kind of `forces` known.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn steps_in_chunks<T: Real, const PNEUMATIC: bool, const FREE: bool>(
    forces: &Forces<T>,
    st: &mut State<T>,
    obs: &mut Observer<T>,
    held: (T, T),
    n0: T,
    steps: u64,
    dt: T,
    chunk: &mut Chunk<T>,
) {
    let half_dt = T::splat(0.5) * dt;
    let mut s = *st;
    let mut n = n0;
    let mut pen_prev = penetration::<_, FREE>(&s);
    let Chunk { pen, f_i } = chunk;
    let mut left = steps as usize;
    while left > 0 {
        let len = left.min(CHUNK);
        for (p, f) in pen[..len].iter_mut().zip(&mut f_i[..len]) {
            *p = forces.step::<PNEUMATIC, FREE>(&mut s, held, half_dt, dt);
            *f = s.ev.f_i;
        }
        obs.observe_chunk(n, dt, pen_prev, &pen[..len], &f_i[..len]);
        pen_prev = pen[len - 1];
        // Step numbers are whole numbers far below 2^53: exact, as n + 1 + 1 + ...
        n = n + T::splat(len as f64);
        left -= len;
    }
    *st = s;
}

/// The lane segment, out of line; on x86-64 the AVX2 build of the same code when the
/// processor has it (the same IEEE operations, wider registers).
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn lane_segment<const N: usize, const PNEUMATIC: bool, const FREE: bool>(
    forces: &Forces<Lanes<N>>,
    st: &mut State<Lanes<N>>,
    obs: &mut Observer<Lanes<N>>,
    held: (Lanes<N>, Lanes<N>),
    n0: Lanes<N>,
    steps: u64,
    dt: Lanes<N>,
    chunk: &mut Chunk<Lanes<N>>,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the processor has AVX2 (checked just above).
            unsafe {
                lane_segment_avx2::<N, PNEUMATIC, FREE>(forces, st, obs, held, n0, steps, dt, chunk)
            };
            return;
        }
    }
    segment_in_chunks::<Lanes<N>, PNEUMATIC, FREE>(forces, st, obs, held, n0, steps, dt, chunk);
}

/// [`segment_in_chunks`] compiled for AVX2: on AVX registers ([`crate::avx2`]) for 4, 8
/// and 16 lanes, on the plain lanes otherwise.
///
/// # Safety
/// Only on a processor with AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[allow(clippy::too_many_arguments)]
unsafe fn lane_segment_avx2<const N: usize, const PNEUMATIC: bool, const FREE: bool>(
    forces: &Forces<Lanes<N>>,
    st: &mut State<Lanes<N>>,
    obs: &mut Observer<Lanes<N>>,
    held: (Lanes<N>, Lanes<N>),
    n0: Lanes<N>,
    steps: u64,
    dt: Lanes<N>,
    chunk: &mut Chunk<Lanes<N>>,
) {
    use crate::avx2::segment;
    // SAFETY: the processor has AVX2 (this function's contract); N = 4 R in each call.
    unsafe {
        match N {
            4 => segment::<N, 1, PNEUMATIC, FREE>(forces, st, obs, held, n0, steps, dt, chunk),
            8 => segment::<N, 2, PNEUMATIC, FREE>(forces, st, obs, held, n0, steps, dt, chunk),
            16 => segment::<N, 4, PNEUMATIC, FREE>(forces, st, obs, held, n0, steps, dt, chunk),
            _ => segment_in_chunks::<Lanes<N>, PNEUMATIC, FREE>(
                forces, st, obs, held, n0, steps, dt, chunk,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::{AfterStop, ProtectiveStopParams};
    use crate::settle::Observation;
    use proptest::prelude::*;

    /// A random impact: actuator, speed, contact point, payload, body region (stiffness,
    /// free body or not), contact damping, protective stop, observation, the cover's
    /// thickness and the link's stiffness.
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
            // The cover's thickness (none: the paper's law; 0: a bare link; up to 10 mm, so
            // that many runs bottom out) and the link behind it (none: rigid).
            (
                prop::option::of(prop_oneof![1 => Just(0.0), 4 => 0.0f64..0.01]),
                prop::option::of(2.5e4f64..1e7),
            ),
        )
            .prop_map(
                |(
                    (a, v, d, payload),
                    (k_h, damping, c, body),
                    (stop, thr, after),
                    (settled, obs_s, ctrl),
                    (thickness, k_link),
                )| {
                    let mut p = ImpactParams::paper();
                    p.simulation.speed_m_per_s = v;
                    p.simulation.contact_distance_m = d;
                    p.payload.mass_kg = payload;
                    p.contact.body_stiffness_n_per_m = k_h;
                    p.contact.body_mass_kg = body;
                    p.contact.cover_thickness_m = thickness;
                    p.contact.link_stiffness_n_per_m = k_link;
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
            // Other lane counts: other groupings of the same runs.
            let four = simulate_lanes::<4>(&refs, RunOptions::default());
            let sixteen = simulate_lanes::<16>(&refs, RunOptions::default());
            prop_assert_eq!(batch.len(), jobs.len());
            for (i, ((p, a), b)) in jobs.iter().zip(&batch).enumerate() {
                let s = bits(&simulate(p, *a, RunOptions::default()));
                prop_assert_eq!(&s, &bits(b));
                prop_assert_eq!(&s, &bits(&four[i]));
                prop_assert_eq!(&s, &bits(&sixteen[i]));
            }
        }

        /// The chunked bookkeeping against the step-by-step one, on random penetrations
        /// (runs in and out of contact, tiny and NaN ones) and random states before the
        /// chunk, lane by lane: every field the same bits, the force extremes the same
        /// numbers (their zero's sign is not used, see `Observer::observe_chunk`). In a
        /// `quiet` chunk no lane makes or loses contact (a lane in contact before it touches
        /// at every step, on a coarse grid of penetrations so that the largest force recurs:
        /// the step of its first occurrence counts), the case of the chunk's short cut.
        #[test]
        fn chunked_bookkeeping_is_the_step_by_step_one(
            lanes in prop::collection::vec(
                (
                    prop::collection::vec(
                        prop_oneof![
                            4 => 1e-6f64..1e-2,
                            3 => -1e-2f64..0.0,
                            1 => Just(0.0),
                            1 => Just(-0.0),
                            1 => Just(f64::NAN),
                            1 => Just(1e-310),
                        ],
                        1..CHUNK,
                    ),
                    (any::<bool>(), any::<bool>(), any::<bool>()),
                    (0.0f64..500.0, 0.0f64..500.0, 0.0f64..500.0),
                    1e3f64..1e5,
                ),
                4,
            ),
            len in 1usize..CHUNK,
            quiet in any::<bool>(),
        ) {
            let lane = |f: &dyn Fn(usize) -> f64| Lanes::<4>(std::array::from_fn(f));
            let mask = |f: &dyn Fn(usize) -> bool| LaneMask::<4>::from_fn(f);
            let at = |i: usize, j: usize| {
                let p = lanes[i].0[j % lanes[i].0.len()];
                match (quiet, lanes[i].1 .0) {
                    (false, _) => p,
                    // In contact throughout: positive, on a 1 mm grid (ties).
                    (true, true) if p > 0.0 => (p * 1e3).ceil() * 1e-3,
                    (true, true) => 2e-3,
                    // Out of contact throughout: zero, negative or NaN.
                    (true, false) => -p.abs(),
                }
            };
            // A cover that never bottoms out (infinite knee).
            let law = ContactLaw {
                series_stiffness_n_per_m: lane(&|i| lanes[i].3),
                ..ContactLaw::uniform(Lanes::splat(f64::INFINITY), DampingLaw::None)
            };
            let pen: Vec<Lanes<4>> = (0..len).map(|j| lane(&|i| at(i, j))).collect();
            let f_i: Vec<Lanes<4>> = pen.iter().map(|&p| law.force_n(p, p)).collect();
            let start = Observer {
                peak: lane(&|i| lanes[i].2 .0),
                n_peak: lane(&|i| i as f64),
                first_peak: lane(&|i| lanes[i].2 .1),
                n_first_peak: lane(&|i| -(i as f64)),
                in_contact: mask(&|i| lanes[i].1 .0),
                lost: mask(&|i| lanes[i].1 .1),
                lost_time: lane(&|i| 0.5 * i as f64),
                contacts: lane(&|i| i as f64),
                after_stop: mask(&|i| lanes[i].1 .2),
                peak_after_stop: lane(&|i| lanes[i].2 .2),
                run_min: lane(&|i| lanes[i].2 .0.min(lanes[i].2 .1)),
                run_max: lane(&|i| lanes[i].2 .0.max(lanes[i].2 .1)),
            };
            let (n0, dt, prev) = (Lanes::splat(7.0), Lanes::splat(1e-5), lane(&|i| at(i, 3)));
            let mut chunked = start;
            chunked.observe_chunk(n0, dt, prev, &pen, &f_i);
            let mut stepped = start;
            let (mut n, mut x_prev) = (n0, prev);
            for (&p, &f) in pen.iter().zip(&f_i) {
                stepped.observe(n, dt, x_prev, p, f);
                x_prev = p;
                n = n + Lanes::splat(1.0);
            }
            let b = |l: Lanes<4>| l.0.map(f64::to_bits);
            prop_assert_eq!(b(chunked.peak), b(stepped.peak));
            prop_assert_eq!(b(chunked.n_peak), b(stepped.n_peak));
            prop_assert_eq!(b(chunked.first_peak), b(stepped.first_peak));
            prop_assert_eq!(b(chunked.n_first_peak), b(stepped.n_first_peak));
            prop_assert_eq!(chunked.in_contact, stepped.in_contact);
            prop_assert_eq!(chunked.lost, stepped.lost);
            prop_assert_eq!(b(chunked.lost_time), b(stepped.lost_time));
            prop_assert_eq!(b(chunked.contacts), b(stepped.contacts));
            prop_assert_eq!(chunked.after_stop, stepped.after_stop);
            prop_assert_eq!(b(chunked.peak_after_stop), b(stepped.peak_after_stop));
            prop_assert_eq!(chunked.run_min.0, stepped.run_min.0);
            prop_assert_eq!(chunked.run_max.0, stepped.run_max.0);
            prop_assert!(f_i.iter().all(|f| f.0.iter().all(|x| *x >= 0.0)));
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
            // f64::max and f64::min leave the sign of a zero result open (of -0 and 0 the
            // lane and the scalar build may give either), so the step uses the ordered
            // forms, whose zero is fixed; otherwise the same bits.
            let (m, lo) = (a.max(b).0[i], a.min(b).0[i]);
            if *x == 0.0 && y == 0.0 {
                assert!(m == 0.0 && lo == 0.0);
            } else {
                assert_eq!(m.to_bits(), x.max(y).to_bits());
                assert_eq!(lo.to_bits(), x.min(y).to_bits());
            }
            assert_eq!(a.copysign(b).0[i].to_bits(), x.copysign(y).to_bits());
            assert_eq!(a.gt(b).get(i), *x > y);
            assert_eq!(a.le(b).get(i), *x <= y);
            let s = Lanes::select(a.lt(b), a, b).0[i];
            assert_eq!(s.to_bits(), if *x < y { *x } else { y }.to_bits());
            // The ordered extremes: f64::max and f64::min when the second is a number.
            if !y.is_nan() {
                assert_eq!(a.max_ordered(b).0[i], x.max(y));
                assert_eq!(a.min_ordered(b).0[i], x.min(y));
                assert_eq!(a.max_ordered(b).0[i].to_bits(), x.max_ordered(y).to_bits());
            }
        }
        // `pick` with the mask in every lane, in none, and in some: the select's value.
        for m in [
            LaneMask::from_fn(|_| true),
            LaneMask::from_fn(|_| false),
            a.gt(b),
        ] {
            let picked = Lanes::pick(m, || a, || b);
            assert_eq!(
                picked.0.map(f64::to_bits),
                Lanes::select(m, a, b).0.map(f64::to_bits)
            );
        }
    }
}
