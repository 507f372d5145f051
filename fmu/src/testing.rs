//! Test support for model crates: a model's exact Jacobian against central finite differences of
//! its derivatives, the variables declared as states against the states, the model's own finite
//! check of its outputs. Used by the model crates' unit tests; these functions assert (they are
//! test code), so nothing in an FMU's C ABI calls them.
#![allow(clippy::panic, clippy::unwrap_used, clippy::expect_used)]

use crate::{Access, Causality, Model, Variability};
use nalgebra::DMatrix;

/// The value reference of `M`'s variable `name` (its position in the declarations).
pub fn vr<M: Model>(name: &str) -> u32 {
    let vars = M::variables();
    let i = vars
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("{} declares no variable {name}", M::INFO.name));
    u32::try_from(i).unwrap()
}

/// Deterministic pseudo-random numbers in [-1, 1) (xorshift), so failures reproduce.
pub fn rand_seq(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Accessors of the Real inputs, in declaration order (the columns of `dfdu`).
fn real_inputs<M: Model>() -> Vec<fn(&mut M) -> &mut f64> {
    M::variables()
        .iter()
        .filter_map(|v| match (v.causality, v.access) {
            (Causality::Input, Access::Real(f)) => Some(f),
            _ => None,
        })
        .collect()
}

/// The model's Jacobian at `(t, x)` (asserting that it provides one).
pub fn exact<M: Model>(m: &M, t: f64, x: &[f64]) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = M::N_STATES;
    let mut dfdx = DMatrix::zeros(n, n);
    let mut dfdu = DMatrix::zeros(n, real_inputs::<M>().len());
    assert!(m.jacobian(t, x, &mut dfdx, &mut dfdu), "no Jacobian");
    (dfdx, dfdu)
}

/// Which difference quotient to take for one direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Central,
    /// `(f(x + h) - f(x)) / h`: at the lower end of an input's range.
    Forward,
    /// `(f(x) - f(x - h)) / h`: at the upper end of an input's range.
    Backward,
}

/// Difference quotient of `f` at 0 with step `h`: central of fourth order (truncation error
/// `O(h^4)`, so that it does not hide a slightly wrong exact Jacobian), one-sided of first order
/// (used on inputs the dynamics are affine in).
fn quotient(f: impl Fn(f64) -> Vec<f64>, h: f64, side: Side) -> Vec<f64> {
    let diff = |a: f64, b: f64| -> Vec<f64> {
        let (fa, fb) = (f(a), f(b));
        fa.iter().zip(&fb).map(|(p, q)| p - q).collect()
    };
    match side {
        Side::Central => {
            let (d1, d2) = (diff(h, -h), diff(2.0 * h, -2.0 * h));
            d1.iter()
                .zip(&d2)
                .map(|(a, b)| (8.0 * a - b) / (12.0 * h))
                .collect()
        }
        Side::Forward => diff(h, 0.0).iter().map(|d| d / h).collect(),
        Side::Backward => diff(0.0, -h).iter().map(|d| d / h).collect(),
    }
}

/// Finite-difference Jacobian of `derivatives` at `(t, x)` with respect to the states
/// (central) and the Real inputs (`input_side`), with steps `rel` relative to each value.
pub fn finite_differences<M: Model>(
    m: &M,
    t: f64,
    x: &[f64],
    input_side: Side,
    rel: f64,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = M::N_STATES;
    let rhs = |m: &M, x: &[f64]| {
        let mut dx = vec![0.0; n];
        m.derivatives(t, x, &mut dx);
        dx
    };
    let mut dfdx = DMatrix::zeros(n, n);
    for j in 0..n {
        let h = rel * x[j].abs().max(1.0);
        let col = quotient(
            |s| {
                let mut xs = x.to_vec();
                xs[j] += s;
                rhs(m, &xs)
            },
            h,
            Side::Central,
        );
        dfdx.set_column(j, &nalgebra::DVector::from_vec(col));
    }
    let inputs = real_inputs::<M>();
    let mut dfdu = DMatrix::zeros(n, inputs.len());
    for (j, input) in inputs.iter().enumerate() {
        let u = *input(&mut m.clone());
        let h = rel * u.abs().max(1.0);
        let col = quotient(
            |s| {
                let mut ms = m.clone();
                *input(&mut ms) = u + s;
                rhs(&ms, x)
            },
            h,
            input_side,
        );
        dfdu.set_column(j, &nalgebra::DVector::from_vec(col));
    }
    (dfdx, dfdu)
}

/// Largest difference between `exact` and `fd`, each entry relative to the largest entry of its
/// row in both matrices together (the scale of that derivative), floored at `floor`.
pub fn discrepancy(
    exact: (&DMatrix<f64>, &DMatrix<f64>),
    fd: (&DMatrix<f64>, &DMatrix<f64>),
    floor: f64,
) -> f64 {
    let mut worst: f64 = 0.0;
    for i in 0..exact.0.nrows() {
        let row_max = exact
            .0
            .row(i)
            .iter()
            .chain(exact.1.row(i).iter())
            .fold(floor, |a, v| a.max(v.abs()));
        for (e, f) in [(exact.0, fd.0), (exact.1, fd.1)] {
            for j in 0..e.ncols() {
                let d = (e[(i, j)] - f[(i, j)]).abs() / row_max;
                assert!(
                    d.is_finite(),
                    "non-finite entry ({i}, {j}): {} vs {}",
                    e[(i, j)],
                    f[(i, j)]
                );
                worst = worst.max(d);
            }
        }
    }
    worst
}

/// Relative steps tried, largest first. Near a singular configuration (large derivatives that
/// change on a short scale) the larger steps have a large truncation error; the differences
/// converge to the exact Jacobian as the step shrinks, until rounding takes over.
const STEPS: [f64; 3] = [1e-4, 1e-5, 1e-6];

/// Checks the Jacobian at `(t, x)` against finite differences: the best of the steps
/// [`STEPS`] must agree to `tol`. Returns that discrepancy.
pub fn check<M: Model>(m: &M, t: f64, x: &[f64], input_side: Side, tol: f64) -> f64 {
    let (jx, ju) = exact(m, t, x);
    let mut best = (f64::INFINITY, None);
    for rel in STEPS {
        let (fx, fu) = finite_differences(m, t, x, input_side, rel);
        let d = discrepancy((&jx, &ju), (&fx, &fu), 1e-12);
        if d < best.0 {
            best = (d, Some((fx, fu)));
        }
    }
    let (d, fd) = best;
    if let Some((fx, fu)) = fd.filter(|_| d >= tol) {
        panic!(
            "Jacobian vs finite differences: {d:.3e} at x = {x:?}\nexact dfdx {jx}fd {fx}exact dfdu {ju}fd {fu}"
        );
    }
    d
}

/// After `set_states(x)` and `outputs(t)`, each variable declared as state `i` (a continuous
/// Real output or local) reads exactly `x[i]`, and there are `N_STATES` of them.
pub fn check_state_variables<M: Model>(m: &mut M, t: f64, x: &[f64]) {
    m.set_states(x);
    m.outputs(t);
    let vars = M::variables();
    let layout = crate::layout::Layout::new(&vars).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        layout.n_states(),
        M::N_STATES,
        "variables declared as states"
    );
    for (i, &vr) in layout.state_vrs.iter().enumerate() {
        let v = &vars[vr as usize];
        let name = v.name;
        assert!(
            matches!(v.causality, Causality::Output | Causality::Local),
            "{name}: causality {:?}",
            v.causality
        );
        assert_eq!(v.variability, Variability::Continuous, "{name}");
        let Access::Real(f) = v.access else {
            panic!("{name} is not Real");
        };
        assert_eq!(*f(m), x[i], "{name} does not show state {i}");
    }
}

/// [`Model::outputs_finite`] of `m` (outputs computed, all finite) answers `Some(true)`, and
/// `Some(false)` with any one Real output made infinite or NaN: it covers every Real output.
pub fn check_outputs_finite<M: Model>(m: &M) {
    assert_eq!(m.outputs_finite(), Some(true), "{}", M::INFO.name);
    for v in M::variables() {
        let (Causality::Output, Access::Real(f)) = (v.causality, v.access) else {
            continue;
        };
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut m = m.clone();
            *f(&mut m) = bad;
            assert_eq!(m.outputs_finite(), Some(false), "{} = {bad}", v.name);
        }
    }
}

/// What [`check_steps_against_fresh_instances`] does to the instance between steps.
pub enum Between {
    /// Nothing.
    Nothing,
    /// Sets these Real values (inputs, tunable parameters).
    Set(Vec<(&'static str, f64)>),
    /// Restores the FMU state taken before this earlier step.
    Restore(usize),
    /// Resets, initializes with `init` again and goes on from the start time.
    Reset,
}

/// Steps one instance of `M` (set up by `init`: parameters set in initialization mode) `steps`
/// times by `h`, doing `between(k)` before step `k`; before each step, a fresh instance is
/// restored from the serialized FMU state and takes the same step. Their Real outputs must
/// agree to the bit after every step: what the first instance keeps from step to step (the
/// system of a [`Model::STEADY_SYSTEM`] model, the transitions) never changes a result, and
/// every value set between steps is seen.
pub fn check_steps_against_fresh_instances<M: Model>(
    init: &dyn Fn(&mut crate::instance::Instance<M>),
    between: &dyn Fn(usize) -> Between,
    h: f64,
    steps: usize,
) {
    use crate::instance::Instance;
    use crate::log::{MemorySink, Status};
    let start = |i: &mut Instance<M>| {
        assert_eq!(i.enter_initialization_mode(), Status::Ok);
        init(i);
        assert_eq!(i.exit_initialization_mode(), Status::Ok);
    };
    let new = || {
        let mut i = Instance::<M>::new("cached", false, Box::new(MemorySink::default())).unwrap();
        start(&mut i);
        i
    };
    let outputs: Vec<u32> = M::variables()
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output && matches!(v.access, Access::Real(_)))
        .map(|(i, _)| u32::try_from(i).unwrap())
        .collect();
    let read = |i: &mut Instance<M>| {
        let mut out = vec![0.0; outputs.len()];
        assert_eq!(i.get(&outputs, &mut out), Status::Ok);
        out.iter().map(|v| v.to_bits()).collect::<Vec<u64>>()
    };
    let mut a = new();
    let mut saved = Vec::new();
    for k in 0..steps {
        match between(k) {
            Between::Nothing => {}
            Between::Set(values) => {
                for (name, v) in values {
                    assert_eq!(a.set(&[vr::<M>(name)], &[v]), Status::Ok, "{name} = {v}");
                }
            }
            Between::Restore(j) => assert_eq!(a.set_state(&saved[j]), Status::Ok),
            Between::Reset => {
                assert_eq!(a.reset(), Status::Ok);
                start(&mut a);
            }
        }
        let state = a.get_state().unwrap();
        let bytes = crate::snapshot::serialize(a.token(), &state).unwrap();
        let mut fresh =
            Instance::<M>::new("fresh", false, Box::new(MemorySink::default())).unwrap();
        let restored = crate::snapshot::deserialize::<M>(fresh.token(), &bytes).unwrap();
        assert_eq!(fresh.set_state(&restored), Status::Ok);
        saved.push(state);
        let t = a.time();
        assert_eq!(a.do_step(t, h), Status::Ok, "step {k} at t = {t}");
        assert_eq!(fresh.do_step(t, h), Status::Ok, "fresh step {k} at t = {t}");
        assert_eq!(
            read(&mut a),
            read(&mut fresh),
            "{}: step {k} at t = {t}",
            M::INFO.name
        );
    }
}
