//! The hybrid stepping loop: exact propagation while the model's mode is affine, DOPRI5
//! otherwise, with state events located by root finding and time events hit exactly.
//!
//! Event detection:
//! - DOPRI5: the indicators are compared at the end of every accepted step, and at the
//!   interior extrema of the states (where a component of the derivative changes sign between
//!   the ends of the step), evaluated on the dense output.
//! - Exact propagation: a long step is checked on equal sub-intervals no longer than
//!   [`CHECK_FRACTION`]` / ρ(A)` (ρ: an upper bound of the spectral radius, see
//!   [`super::linear::spectral_radius_bound`]); an oscillation then gets at least
//!   `2π / 0.2 ≈ 31` checks per period, so a threshold crossed and re-crossed within one
//!   communication step is still seen. In addition, when some state component reaches an
//!   extremum inside a sub-interval (its derivative `A x + b` changes sign between the ends),
//!   the indicators are also evaluated at that extremum, estimated on the cubic Hermite
//!   interpolant of the ends; this catches the double crossing of a thrown mass under constant
//!   force (nilpotent `A`, ρ = 0) in a single long step. A detection there is confirmed with the
//!   exact solution before it counts.
//!
//! Limits: a crossing pair closer together than the checks resolve (a touch within one
//! sub-interval away from any state extremum) is not seen. Events that accumulate (a ball
//! bouncing with restitution < 1) are followed down to the time resolution; more than
//! [`MAX_EVENTS_PER_INSTANT`] events within a thousand bracket widths are an error, and keeping a
//! body at rest is the model's job.
//!
//! At the earliest crossing the bracket is narrowed (see [`super::roots`]) on the exact
//! solution (fresh exponential) or on the DOPRI5 dense output; the model gets the states at the
//! right end of the bracket, where the crossed indicators already have their new sign.

use super::dopri::{Controller, Stages};
use super::events::{adopt, all_finite, any_crossed, crossed, first_non_finite, margin};
use super::extrema::{hermite, hermite_extrema};
use super::flow::Flow;
use super::linear::{Propagation, TransitionCache, affine, mul, step_affine};
use super::roots::{locate, width_at};
use super::{Advance, Span};
use crate::model::{Context, Model, ModelResult};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Longest checked sub-interval of exact propagation, as a fraction of `1 / ρ(A)`.
pub const CHECK_FRACTION: f64 = 0.2;
/// Upper limit of checked sub-intervals in one exact step (beyond it the checks get coarser).
pub const MAX_SUB_INTERVALS: f64 = 1.0e6;
/// Events closer together than this many bracket widths count as one instant.
const SAME_INSTANT_WIDTHS: f64 = 1000.0;
/// More events than this at one instant is an error (chattering, Zeno behaviour).
pub const MAX_EVENTS_PER_INSTANT: usize = 1000;
/// Work allowed in one `advance` call, in units of one DOPRI5 step (accepted or rejected), one
/// checked sub-interval of exact propagation, or one segment between events. Beyond it the call
/// stops where it is (the states consistent there) and says so, so that no host call runs for
/// long: at most about 1 s of the slowest model's steps (the arm, about 5 us a step).
pub const WORK_BUDGET: usize = 200_000;

/// Advances a model in time with exact propagation or adaptive Runge-Kutta and event location.
///
/// The serialized fields are everything that influences future results besides the model:
/// the step size control of DOPRI5 and the reference signs of the indicators. The rest is a
/// cache of values recomputed identically on demand.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Engine {
    ctl: Controller,
    signs: Vec<i8>,
    #[serde(skip)]
    work: Work,
}

/// Work vectors and caches; never serialized, never changes results.
#[derive(Debug, Clone, Default)]
struct Work {
    n: usize,
    m: usize,
    sized: bool,
    x: Vec<f64>,
    x1: Vec<f64>,
    c: Vec<f64>,
    dx0: Vec<f64>,
    dx1: Vec<f64>,
    xs: Vec<f64>,
    z: Vec<f64>,
    z1: Vec<f64>,
    zs: Vec<f64>,
    crossed: Vec<bool>,
    a: DMatrix<f64>,
    b: DVector<f64>,
    cache: TransitionCache,
    /// `a` and `b` hold what `Model::linear` returned for the model's current values (and
    /// `cache` has `a` selected): kept between steps for a model with
    /// [`Model::STEADY_SYSTEM`] until the system may have changed ([`Engine::system_changed`],
    /// an event, a `step_begin` that said so).
    known: bool,
    /// `z` holds the indicators of the model's current values at the states in `x`, where the
    /// last `advance` ended (kept for a model with [`Model::STEADY_INDICATORS`], so that the
    /// next step starting from these states does not evaluate and check them again).
    z_known: bool,
    /// What `Model::linear` returned when `known`.
    affine: bool,
    /// `c` holds `Psi b` of the known system for the sub-interval of these bits.
    c_for: Option<u64>,
    /// The flow inside the current sub-interval, for trial times (recomputed per sub-interval).
    flow: Flow,
    /// Work space of the trial times the flow's series does not cover.
    trial: Propagation,
    stages: Stages,
    /// Work left in the current `advance` call ([`WORK_BUDGET`]).
    budget: usize,
}

/// How a segment ended.
enum Segment {
    /// The stop time was reached; `x` holds the states there.
    Reached,
    /// A state event at this time; `x` and `z` hold states and indicators there.
    Event(f64),
    /// The work budget ran out at this time (an accepted step); `x` holds the states there.
    Exhausted(f64),
}

impl Work {
    #[inline(always)]
    fn ensure(&mut self, n: usize, m: usize) {
        if !(self.sized && self.n == n && self.m == m) {
            self.resize(n, m);
        }
    }

    #[cold]
    #[inline(never)]
    fn resize(&mut self, n: usize, m: usize) {
        self.n = n;
        self.m = m;
        for v in [
            &mut self.x,
            &mut self.x1,
            &mut self.c,
            &mut self.dx0,
            &mut self.dx1,
            &mut self.xs,
        ] {
            v.resize(n, 0.0);
        }
        for v in [&mut self.z, &mut self.z1, &mut self.zs] {
            v.resize(m, 0.0);
        }
        self.crossed.resize(m, false);
        self.a = DMatrix::zeros(n, n);
        self.b = DVector::zeros(n);
        self.cache.clear();
        self.forget();
        self.c_for = None;
        self.stages.resize(n);
        self.sized = true;
    }

    /// The model's values may have changed: its system and its indicators are asked for anew.
    #[inline]
    fn forget(&mut self) {
        self.known = false;
        self.z_known = false;
    }

    /// The states at the start of a step into `x`; true when they have the bits of those
    /// `z_known` was kept for, so that `z` holds their indicators.
    #[inline]
    fn start_states<M: Model>(&mut self, model: &M) -> bool {
        let n = M::N_STATES;
        let keep = M::STEADY_INDICATORS && self.z_known && n <= 8;
        self.z_known = false;
        if !keep {
            model.states(&mut self.x);
            return false;
        }
        let mut now = [0.0f64; 8];
        model.states(&mut now[..n]);
        let same = now[..n]
            .iter()
            .zip(&self.x[..n])
            .fold(true, |same, (a, b)| same & (a.to_bits() == b.to_bits()));
        self.x[..n].copy_from_slice(&now[..n]);
        same
    }

    /// Whether the current mode is affine, with `a` and `b` its system and `a` selected in the
    /// cache: asked of the model unless still known ([`Work::known`]).
    #[inline]
    fn system<M: Model>(&mut self, model: &M) -> bool {
        if M::STEADY_SYSTEM && self.known {
            return self.affine;
        }
        self.a.as_mut_slice().fill(0.0);
        self.b.as_mut_slice().fill(0.0);
        self.c_for = None;
        self.affine = model.linear(&mut self.a, &mut self.b);
        if self.affine {
            self.cache.select(&self.a);
        }
        self.known = M::STEADY_SYSTEM;
        self.affine
    }

    /// The whole of an exact step without indicators and without a time event in it, with the
    /// system known: `x <- Phi x + Psi b` from the cached transition. `None` when the step needs
    /// the general loop. The same operations as that loop's, so the same bits.
    ///
    /// A model without states and indicators (a function of time) has nothing to do in a step
    /// without a time event.
    #[inline]
    fn quick_step<M: Model>(&mut self, model: &mut M, t: f64, t_end: f64) -> Option<ModelResult> {
        let stateless = M::N_EVENT_INDICATORS == 0 && M::N_STATES == 0;
        let affine = M::STEADY_SYSTEM
            && M::N_EVENT_INDICATORS == 0
            && M::N_STATES > 0
            && self.known
            && self.affine;
        if !((stateless || affine) && t < t_end) {
            return None;
        }
        if model
            .next_time_event(t)
            .is_some_and(|te| te > t && te <= t_end)
        {
            return None;
        }
        if stateless {
            return Some(Ok(()));
        }
        Some(self.affine_step(model, t, t_end))
    }

    fn affine_step<M: Model>(&mut self, model: &mut M, t: f64, t_end: f64) -> ModelResult {
        // Slices of the model's constant length: the loops unroll.
        // Up to eight states the step works on the stack, whose lengths the compiler knows
        // (no bounds checks, no loads of the scratch vectors' lengths).
        let n = M::N_STATES;
        let (mut xs, mut x1s) = ([0.0f64; 8], [0.0f64; 8]);
        let (x, x1) = if n <= 8 {
            (&mut xs[..n], &mut x1s[..n])
        } else {
            (&mut self.x[..n], &mut self.x1[..n])
        };
        model.states(x);
        let tr = self.cache.get(t_end - t)?;
        step_affine(&tr.phi, &tr.psi, x, &self.b.as_slice()[..n], x1);
        // Every state at `t` enters every state at `t_end` through a product, and an infinity
        // or a NaN times anything is not finite: finite states at the end were finite at the
        // start, so one check does; on failure, the start is checked first, as the loop does.
        if !all_finite(x1) {
            check_states(x, t)?;
            check_states(x1, t_end)?;
        }
        model.set_states(x1);
        Ok(())
    }
}

#[inline]
fn check_states(x: &[f64], t: f64) -> ModelResult {
    check_finite(x, t, "state", ": the integration diverged")
}

#[inline]
fn check_indicators(z: &[f64], t: f64) -> ModelResult {
    check_finite(z, t, "event indicator", "")
}

/// OK when every value is finite, else which one is not (`what` and `why` name it in the
/// message).
#[inline]
fn check_finite(v: &[f64], t: f64, what: &str, why: &str) -> ModelResult {
    // The common case first, as one branch-free pass.
    if all_finite(v) {
        return Ok(());
    }
    not_finite(v, t, what, why)
}

#[cold]
#[inline(never)]
fn not_finite(v: &[f64], t: f64, what: &str, why: &str) -> ModelResult {
    match first_non_finite(v) {
        Some(i) => Err(format!(
            "{what} {i} is not finite ({}) at t = {t}{why}",
            v[i]
        )),
        None => Ok(()),
    }
}

/// Number of checked sub-intervals for an exact step `h` with spectral radius bound `rho`.
fn sub_intervals(h: f64, rho: f64) -> usize {
    let r = h * rho / CHECK_FRACTION;
    if r.is_nan() || r <= 1.0 {
        return 1;
    }
    // Truncation is intended: a whole number no larger than the limit.
    r.ceil().min(MAX_SUB_INTERVALS) as usize
}

/// The states at `tau` into the current sub-interval from its start `x`: from the flow's
/// `series` where it was found usable, else from a new exponential in `trial`'s work space.
#[inline]
fn inside(
    series: Option<&Flow>,
    trial: &mut Propagation,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    x: &[f64],
    tau: f64,
    out: &mut [f64],
) -> ModelResult {
    match series {
        Some(flow) => {
            flow.eval(tau, out);
            Ok(())
        }
        None => trial.propagate(a, b, x, tau, out),
    }
}

impl Work {
    /// Exact propagation from `(t, x)` to `stop` with event checks; `z` holds the indicators at
    /// `t` on entry.
    fn linear_segment<M: Model>(
        &mut self,
        model: &M,
        signs: &[i8],
        t: f64,
        stop: f64,
    ) -> ModelResult<Segment> {
        let Work {
            x,
            x1,
            c,
            dx0,
            dx1,
            xs,
            z,
            z1,
            zs,
            a,
            b,
            cache,
            c_for,
            flow,
            trial,
            m,
            budget,
            ..
        } = self;
        // Slices of the model's constant lengths: the checks on them unroll.
        let (ns, nz) = (M::N_STATES, M::N_EVENT_INDICATORS);
        let signs = &signs[..nz];
        let h = stop - t;
        let checks = *m > 0;
        let n_sub = if checks {
            sub_intervals(h, cache.rho())
        } else {
            1
        };
        *budget = budget.saturating_sub(n_sub);
        let hs = if n_sub == 1 { h } else { h / n_sub as f64 };
        let tr = cache.get(hs)?;
        if !checks {
            step_affine(&tr.phi, &tr.psi, x, b.as_slice(), x1);
            check_states(&x1[..ns], stop)?;
            std::mem::swap(x, x1);
            return Ok(Segment::Reached);
        }
        let h_tr = tr.h;
        // `Psi b` changes only with the system and the sub-interval.
        if *c_for != Some(hs.to_bits()) {
            mul(&tr.psi, b.as_slice(), c);
            *c_for = Some(hs.to_bits());
        }
        // Derivatives at the ends of each sub-interval, for the extremum checks.
        affine(a, &x[..ns], &b.as_slice()[..ns], &mut dx0[..ns]);
        let mut ta = t;
        for k in 1..=n_sub {
            let tb = if k == n_sub { stop } else { t + k as f64 * hs };
            affine(&tr.phi, &x[..ns], &c[..ns], &mut x1[..ns]);
            check_states(&x1[..ns], tb)?;
            model.event_indicators(tb, x1, z1);
            check_indicators(&z1[..nz], tb)?;
            affine(a, &x1[..ns], &b.as_slice()[..ns], &mut dx1[..ns]);
            // Earliest evidence of a crossing in [ta, tb]: the end itself, or a confirmed
            // crossing at an interior extremum of some state.
            let mut right = if any_crossed(signs, &z1[..nz]) {
                Some(tb)
            } else {
                None
            };
            let hk = tb - ta;
            // States inside the sub-interval, for trial times: from the series of the flow
            // where it is as accurate as an exponential (prepared on first need), else from a
            // new exponential.
            let mut series: Option<bool> = None;
            let tau_max = hk.max(h_tr);
            let mut best_inner: Option<f64> = None;
            // The series from the sub-interval's start, on slices of constant length.
            macro_rules! prepare_series {
                () => {
                    flow.prepare(
                        a,
                        &x[..ns],
                        &dx0[..ns],
                        tau_max,
                        h_tr,
                        &x1[..ns],
                        &dx1[..ns],
                    )
                };
            }
            hermite_extrema(&x[..ns], &dx0[..ns], &x1[..ns], &dx1[..ns], hk, |th| {
                let ti = ta + th * hk;
                if ti <= ta || ti >= tb || best_inner.is_some_and(|bi| bi <= ti) {
                    return Ok(());
                }
                hermite(x, dx0, x1, dx1, hk, th, xs);
                model.event_indicators(ti, xs, zs);
                if any_crossed(signs, &zs[..nz]) {
                    let usable = *series.get_or_insert_with(|| prepare_series!());
                    inside(usable.then_some(&*flow), trial, a, b, x, ti - ta, xs)?;
                    model.event_indicators(ti, xs, zs);
                    if any_crossed(signs, &zs[..nz]) {
                        best_inner = Some(ti);
                    }
                }
                Ok(())
            })?;
            if let Some(ti) = best_inner {
                right = Some(ti);
            }
            if let Some(tb_ev) = right {
                // Right end of the bracket: states and indicators there.
                let usable = *series.get_or_insert_with(|| prepare_series!());
                if tb_ev < tb {
                    inside(usable.then_some(&*flow), trial, a, b, x, tb_ev - ta, x1)?;
                    model.event_indicators(tb_ev, x1, z1);
                }
                let ga = margin(signs, &z[..nz]);
                let gb = margin(signs, &z1[..nz]);
                let (_, t_right) = locate(
                    |tau| {
                        inside(usable.then_some(&*flow), trial, a, b, x, tau - ta, xs)?;
                        model.event_indicators(tau, xs, zs);
                        let g = margin(signs, &zs[..nz]);
                        if g < 0.0 {
                            x1.copy_from_slice(xs);
                            z1.copy_from_slice(zs);
                        }
                        Ok(g)
                    },
                    ta,
                    ga,
                    tb_ev,
                    gb,
                )?;
                std::mem::swap(x, x1);
                std::mem::swap(z, z1);
                check_states(&x[..ns], t_right)?;
                return Ok(Segment::Event(t_right));
            }
            // No crossing: the indicators only refine their unknown references.
            std::mem::swap(x, x1);
            std::mem::swap(z, z1);
            std::mem::swap(dx0, dx1);
            ta = tb;
        }
        Ok(Segment::Reached)
    }

    /// DOPRI5 from `(t, x)` to `stop` with event checks at every accepted step.
    fn dopri_segment<M: Model>(
        &mut self,
        model: &M,
        ctl: &mut Controller,
        signs: &mut [i8],
        t0: f64,
        stop: f64,
        tol: f64,
    ) -> ModelResult<Segment> {
        let Work {
            x,
            x1,
            xs,
            z,
            z1,
            zs,
            stages: st,
            m,
            budget,
            ..
        } = self;
        let mut f = |t: f64, y: &[f64], dy: &mut [f64]| model.derivatives(t, y, dy);
        let mut t = t0;
        f(t, x, &mut st.k1);
        check_states(&st.k1, t).map_err(|e| format!("derivative: {e}"))?;
        if !(ctl.h > 0.0 && ctl.h.is_finite()) {
            ctl.h = st.initial_step(&mut f, t, x, tol, stop - t);
        }
        while t < stop {
            if *budget == 0 {
                return Ok(Segment::Exhausted(t));
            }
            *budget -= 1;
            let remaining = stop - t;
            let clipped = ctl.h * 1.01 >= remaining;
            let h = if clipped { remaining } else { ctl.h };
            let t_new = if clipped { stop } else { t + h };
            let err = st.step(&mut f, t, t_new, x, h, tol);
            if !ctl.update(h, err, clipped) {
                if ctl.h <= 16.0 * f64::EPSILON * t.abs().max(1.0) {
                    return Err(format!(
                        "step size underflow at t = {t} (h = {:e}): the model is too stiff or \
                         singular for the explicit solver",
                        ctl.h
                    ));
                }
                continue;
            }
            check_states(&st.y_new, t_new)?;
            if *m > 0 {
                model.event_indicators(t_new, &st.y_new, z1);
                check_indicators(z1, t_new)?;
                x1.copy_from_slice(&st.y_new);
                // A crossing at the end, or at an interior extremum of some state (dense
                // output there): the earliest one bounds the bracket.
                let mut right = if any_crossed(signs, z1) {
                    Some(t_new)
                } else {
                    None
                };
                let st_ref = &*st;
                hermite_extrema(x, &st_ref.k1, &st_ref.y_new, &st_ref.k7, h, |th| {
                    let ti = t + th * h;
                    if ti <= t || ti >= t_new || right.is_some_and(|r| r <= ti) {
                        return Ok(());
                    }
                    st_ref.dense(x, h, th, xs);
                    model.event_indicators(ti, xs, zs);
                    if any_crossed(signs, zs) {
                        right = Some(ti);
                        x1.copy_from_slice(xs);
                        z1.copy_from_slice(zs);
                    }
                    Ok(())
                })?;
                if let Some(t_b) = right {
                    let ga = margin(signs, z);
                    let gb = margin(signs, z1);
                    let x0 = &*x;
                    let (_, t_right) = locate(
                        |tau| {
                            st_ref.dense(x0, h, (tau - t) / h, xs);
                            model.event_indicators(tau, xs, zs);
                            let g = margin(signs, zs);
                            if g < 0.0 {
                                x1.copy_from_slice(xs);
                                z1.copy_from_slice(zs);
                            }
                            Ok(g)
                        },
                        t,
                        ga,
                        t_b,
                        gb,
                    )?;
                    std::mem::swap(x, x1);
                    std::mem::swap(z, z1);
                    check_states(x, t_right)?;
                    return Ok(Segment::Event(t_right));
                }
                adopt(signs, z1);
                std::mem::swap(z, z1);
            }
            t = t_new;
            x.copy_from_slice(&st.y_new);
            std::mem::swap(&mut st.k1, &mut st.k7);
        }
        Ok(Segment::Reached)
    }
}

impl Engine {
    /// Takes over the caches of `old` (exponentials of earlier steps), which never change
    /// results: an instance reset with `fmi2Reset` and run again with the same parameters
    /// does not recompute them.
    pub fn keep_caches_of(&mut self, old: Engine) {
        self.work = old.work;
        self.work.forget();
    }

    /// The model's values changed from outside the engine (a value set, an initialization, an
    /// FMU state restored, an event handled by the host): the next [`Engine::advance_tracked`]
    /// asks `Model::linear` again.
    pub fn system_changed(&mut self) {
        self.work.forget();
    }

    /// An engine sized for `M` (sizes are also fixed lazily, e.g. after deserialization).
    pub fn new<M: Model>() -> Self {
        let mut e = Engine {
            signs: vec![0; M::N_EVENT_INDICATORS],
            ..Engine::default()
        };
        e.work.ensure(M::N_STATES, M::N_EVENT_INDICATORS);
        e
    }

    /// Number of matrix exponentials computed for cached transitions (diagnostics: a changed
    /// `b` or a repeated step size must not add any).
    pub fn transitions_computed(&self) -> u64 {
        self.work.cache.misses()
    }

    /// Step size DOPRI5 will try next (0 before the first nonlinear step).
    pub fn step_size(&self) -> f64 {
        self.ctl.h
    }

    /// Advances `model` from `t` to `t_end`, locating and handling every state and time event.
    ///
    /// With `early_return`, returns right after the first event with its time; otherwise
    /// reaches `t_end` and reports whether any event happened. The final states are written
    /// with `set_states` (outputs are not computed here). The model's system is asked for anew:
    /// the caller may have changed any of its values.
    pub fn advance<M: Model>(
        &mut self,
        model: &mut M,
        t: f64,
        t_end: f64,
        tolerance: f64,
        early_return: bool,
        ctx: &mut Context,
    ) -> ModelResult<Advance> {
        self.work.forget();
        let span = Span {
            t,
            t_end,
            tolerance,
            early_return,
        };
        self.advance_tracked(model, span, ctx)
    }

    /// [`Engine::advance`] for a caller that reports every change it makes to the model's
    /// values with [`Engine::system_changed`] (the FMU instance does): the system of a model
    /// with [`Model::STEADY_SYSTEM`] is then kept from the previous call.
    #[inline]
    pub fn advance_tracked<M: Model>(
        &mut self,
        model: &mut M,
        span: Span,
        ctx: &mut Context,
    ) -> ModelResult<Advance> {
        if ctx.take_system_changed() {
            self.work.forget();
        }
        let (t, t_end, tol) = (span.t, span.t_end, span.tolerance);
        // Finite values times zero are zero, the others NaN: one branch for the three.
        let valid = t * 0.0 + t_end * 0.0 + tol * 0.0 == 0.0 && tol > 0.0;
        if valid && let Some(done) = self.work.quick_step(model, t, t_end) {
            done?;
            return Ok(Advance {
                time: t_end,
                event: false,
                exhausted: false,
            });
        }
        self.advance_loop(model, span, ctx)
    }

    /// The general loop of [`Engine::advance_tracked`]: segments between events, time events,
    /// event handling.
    #[inline(never)]
    fn advance_loop<M: Model>(
        &mut self,
        model: &mut M,
        span: Span,
        ctx: &mut Context,
    ) -> ModelResult<Advance> {
        let Span {
            t,
            t_end,
            tolerance,
            early_return,
        } = span;
        // Finite values times zero are zero, the others NaN.
        if !(t * 0.0 + t_end * 0.0 == 0.0 && t_end >= t) {
            return Err(format!("cannot advance from t = {t} to {t_end}"));
        }
        if !(tolerance * 0.0 == 0.0 && tolerance > 0.0) {
            return Err(format!(
                "solver tolerance must be positive, got {tolerance}"
            ));
        }
        let (n, m) = (M::N_STATES, M::N_EVENT_INDICATORS);
        let w = &mut self.work;
        w.ensure(n, m);
        if self.signs.len() != m {
            self.signs.resize(m, 0);
        }
        // Where the last step ended with checked indicators, they hold at these states.
        let kept = w.start_states(model);
        check_states(&w.x[..n], t)?;
        if m > 0 {
            if !kept {
                model.event_indicators(t, &w.x, &mut w.z);
                check_indicators(&w.z[..m], t)?;
            }
            adopt(&mut self.signs[..m], &w.z[..m]);
        }
        // Whether the last segment was exact and reached its end: it left the indicators at
        // the final states in `z`.
        let mut exact_end = false;
        let mut now = t;
        let mut any_event = false;
        let mut instant = (f64::NAN, 0usize);
        w.budget = WORK_BUDGET;
        let mut exhausted = false;
        while now < t_end {
            if w.budget == 0 {
                exhausted = true;
                break;
            }
            w.budget -= 1;
            let time_event = model
                .next_time_event(now)
                .filter(|&te| te > now && te <= t_end);
            let stop = time_event.unwrap_or(t_end);
            let segment = if n == 0 && m == 0 {
                // Nothing moves continuously and nothing is watched: only time events matter.
                Segment::Reached
            } else if n > 0 && w.system(model) {
                let s = w.linear_segment(model, &self.signs, now, stop)?;
                exact_end = matches!(s, Segment::Reached);
                s
            } else {
                exact_end = false;
                w.dopri_segment(model, &mut self.ctl, &mut self.signs, now, stop, tolerance)?
            };
            let state_event = match segment {
                Segment::Reached => {
                    now = stop;
                    false
                }
                Segment::Event(te) => {
                    now = te;
                    true
                }
                Segment::Exhausted(te) => {
                    now = te;
                    exhausted = true;
                    break;
                }
            };
            if state_event {
                model.set_states(&w.x);
                crossed(&self.signs, &w.z, &mut w.crossed);
                adopt(&mut self.signs, &w.z);
                model.event(now, &w.crossed, ctx)?;
            }
            let timed = time_event.is_some_and(|te| now >= te);
            if timed {
                if !state_event {
                    model.set_states(&w.x);
                }
                model.time_event(now, ctx)?;
            }
            if state_event || timed {
                w.known = false;
                any_event = true;
                if instant.0.is_nan() || now - instant.0 > SAME_INSTANT_WIDTHS * width_at(now) {
                    instant = (now, 1);
                } else {
                    instant.1 += 1;
                    if instant.1 > MAX_EVENTS_PER_INSTANT {
                        return Err(format!(
                            "more than {MAX_EVENTS_PER_INSTANT} events at t = {now}: the model \
                             keeps triggering events without time advancing (chattering or \
                             Zeno behaviour)"
                        ));
                    }
                }
                // The model may have switched its mode or reset its states.
                model.states(&mut w.x);
                check_states(&w.x[..n], now)?;
                if m > 0 {
                    model.event_indicators(now, &w.x, &mut w.z);
                    check_indicators(&w.z[..m], now)?;
                    adopt(&mut self.signs[..m], &w.z[..m]);
                }
                if early_return {
                    model.set_states(&w.x);
                    return Ok(Advance {
                        time: now,
                        event: true,
                        exhausted: false,
                    });
                }
            }
        }
        model.set_states(&w.x);
        // Events and time events leave the loop's flags as they are: only a call without any
        // keeps the indicators.
        w.z_known = M::STEADY_INDICATORS && m > 0 && exact_end && !any_event && !exhausted;
        Ok(Advance {
            time: if exhausted { now } else { t_end },
            event: any_event && !exhausted,
            exhausted,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sub_interval_rule() {
        assert_eq!(sub_intervals(1e-3, 0.0), 1);
        assert_eq!(sub_intervals(1e-3, 100.0), 1);
        assert_eq!(sub_intervals(1.0, 100.0), 500);
        assert_eq!(sub_intervals(1e9, 1e9), MAX_SUB_INTERVALS as usize);
        assert_eq!(
            sub_intervals(1.0, f64::INFINITY),
            MAX_SUB_INTERVALS as usize
        );
    }
}
