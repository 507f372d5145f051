//! Exact propagation of affine systems `x' = A x + b` with `b` held constant over a step.
//!
//! For a step `h`, `x(t + h) = Φ(h) x(t) + Ψ(h) b` with `Φ(h) = e^{Ah}` and
//! `Ψ(h) = ∫₀ʰ e^{As} ds`, both from one series ([`super::expm`]), which stays exact for
//! singular `A` (integrators, free masses), where `A⁻¹(Φ - I)` would not exist.

use crate::math::PortableMath as _;
use crate::model::ModelResult;
use nalgebra::{DMatrix, DVector};

/// `Φ(h)` and `Ψ(h)` for one step size.
#[derive(Debug, Clone)]
pub struct Transition {
    pub h: f64,
    pub phi: DMatrix<f64>,
    pub psi: DMatrix<f64>,
}

/// No transition yet: a NaN step, which no lookup matches, and empty matrices that
/// [`transition_into`] sizes.
impl Default for Transition {
    fn default() -> Self {
        Transition {
            h: f64::NAN,
            phi: DMatrix::zeros(0, 0),
            psi: DMatrix::zeros(0, 0),
        }
    }
}

/// Computes `Φ(h) = e^{Ah}` and `Ψ(h) = ∫₀ʰ e^{As} ds` ([`super::expm`]).
pub fn transition(a: &DMatrix<f64>, h: f64) -> ModelResult<Transition> {
    let mut tr = Transition::default();
    transition_into(a, h, &mut tr)?;
    Ok(tr)
}

/// [`transition`] into `tr`, whose matrices are reused when they have the size already: a
/// transition recomputed in a full cache slot or for a trial time allocates nothing. On an
/// error `tr` holds no transition (its `h` is NaN, which no lookup matches).
pub fn transition_into(a: &DMatrix<f64>, h: f64, tr: &mut Transition) -> ModelResult {
    let n = a.nrows();
    for m in [&mut tr.phi, &mut tr.psi] {
        if m.shape() != (n, n) {
            *m = DMatrix::zeros(n, n);
        }
    }
    tr.h = f64::NAN;
    super::expm::phi_psi(
        a.as_slice(),
        n,
        h,
        tr.phi.as_mut_slice(),
        tr.psi.as_mut_slice(),
    )
    .map_err(|e| format!("exact propagation: {e}"))?;
    tr.h = h;
    Ok(())
}

/// `out = m * x + c` on column-major storage, without allocating; fixed sizes (1 to 8 states)
/// unroll completely, with the same order of additions as the general loop (the same bits).
#[inline]
pub fn affine(m: &DMatrix<f64>, x: &[f64], c: &[f64], out: &mut [f64]) {
    let data = m.as_slice();
    match out.len() {
        1 => affine_fixed::<1>(data, x, c, out),
        2 => affine_fixed::<2>(data, x, c, out),
        3 => affine_fixed::<3>(data, x, c, out),
        4 => affine_fixed::<4>(data, x, c, out),
        5 => affine_fixed::<5>(data, x, c, out),
        6 => affine_fixed::<6>(data, x, c, out),
        7 => affine_fixed::<7>(data, x, c, out),
        8 => affine_fixed::<8>(data, x, c, out),
        n => {
            out.copy_from_slice(&c[..n]);
            for (j, &xj) in x.iter().enumerate() {
                let col = &data[j * n..(j + 1) * n];
                for (o, &mij) in out.iter_mut().zip(col) {
                    *o += mij * xj;
                }
            }
        }
    }
}

/// [`affine`] for `N` states, accumulating in registers; inline, so that the caller's known
/// lengths remove its slice checks and the call.
#[inline]
fn affine_fixed<const N: usize>(m: &[f64], x: &[f64], c: &[f64], out: &mut [f64]) {
    let (m, x) = (&m[..N * N], &x[..N]);
    let mut acc = [0.0f64; N];
    acc.copy_from_slice(&c[..N]);
    for j in 0..N {
        let xj = x[j];
        for i in 0..N {
            acc[i] += m[j * N + i] * xj;
        }
    }
    out[..N].copy_from_slice(&acc);
}

/// `out = phi * x + psi * b` in one pass over both column-major matrices, without allocating:
/// the whole of an exact step when no indicator needs checking.
#[inline]
pub fn step_affine(phi: &DMatrix<f64>, psi: &DMatrix<f64>, x: &[f64], b: &[f64], out: &mut [f64]) {
    let (p, q) = (phi.as_slice(), psi.as_slice());
    // Fixed sizes unroll completely (the models have 1 to 8 states); the order of the additions
    // is the same in every branch, so the result is the same to the bit.
    match out.len() {
        1 => step_fixed::<1>(p, q, x, b, out),
        2 => step_fixed::<2>(p, q, x, b, out),
        3 => step_fixed::<3>(p, q, x, b, out),
        4 => step_fixed::<4>(p, q, x, b, out),
        5 => step_fixed::<5>(p, q, x, b, out),
        6 => step_fixed::<6>(p, q, x, b, out),
        7 => step_fixed::<7>(p, q, x, b, out),
        8 => step_fixed::<8>(p, q, x, b, out),
        n => {
            out.fill(0.0);
            for j in 0..n {
                let (xj, bj) = (x[j], b[j]);
                let pc = &p[j * n..(j + 1) * n];
                let qc = &q[j * n..(j + 1) * n];
                for ((o, &pij), &qij) in out.iter_mut().zip(pc).zip(qc) {
                    *o += pij * xj + qij * bj;
                }
            }
        }
    }
}

/// [`step_affine`] for `N` states, accumulating in registers.
fn step_fixed<const N: usize>(p: &[f64], q: &[f64], x: &[f64], b: &[f64], out: &mut [f64]) {
    let (p, q, x, b) = (&p[..N * N], &q[..N * N], &x[..N], &b[..N]);
    let mut acc = [0.0f64; N];
    for j in 0..N {
        let (xj, bj) = (x[j], b[j]);
        for i in 0..N {
            acc[i] += p[j * N + i] * xj + q[j * N + i] * bj;
        }
    }
    out[..N].copy_from_slice(&acc);
}

/// `out = m * x` on column-major storage, without allocating: [`affine`] from zero, the same
/// additions as the general loop.
pub fn mul(m: &DMatrix<f64>, x: &[f64], out: &mut [f64]) {
    let n = out.len();
    if (1..=8).contains(&n) {
        let zero = [0.0; 8];
        return affine(m, x, &zero[..n], out);
    }
    out.fill(0.0);
    let data = m.as_slice();
    for (j, &xj) in x.iter().enumerate() {
        let col = &data[j * n..(j + 1) * n];
        for (o, &mij) in out.iter_mut().zip(col) {
            *o += mij * xj;
        }
    }
}

/// An upper bound of the spectral radius of `a` (Gelfand: `ρ(A) <= ‖A^k‖^{1/k}` for every
/// `k`), the minimum over `k = 1, 2, 4, …, 64` in the 1-norm. No eigenvalue iteration, so it
/// cannot fail to converge; it is exactly 0 for nilpotent matrices and overestimates by at most
/// about `κ^{1/64}` for a diagonalizable matrix whose eigenvectors have condition number `κ`.
pub fn spectral_radius_bound(a: &DMatrix<f64>) -> f64 {
    let n = a.nrows();
    // Two matrices on the stack for up to 8 states (the models'), else on the heap.
    let mut stack = [0.0f64; 2 * 64];
    let mut heap = Vec::new();
    let space: &mut [f64] = if n <= 8 {
        &mut stack[..2 * n * n]
    } else {
        heap.resize(2 * n * n, 0.0);
        &mut heap
    };
    let (mut m, mut next) = space.split_at_mut(n * n);
    m.copy_from_slice(a.as_slice());
    let mut log_scale = 0.0_f64; // A^(2^k) = e^log_scale * m
    let mut best_log = f64::INFINITY;
    let mut k = 1.0_f64;
    for step in 0..7 {
        let norm = m
            .chunks(n.max(1))
            .map(|c| c.iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        if norm == 0.0 {
            return 0.0;
        }
        if !norm.is_finite() {
            return f64::INFINITY;
        }
        let ln = norm.ln_p();
        best_log = best_log.min((log_scale + ln) / k);
        if step == 6 {
            break;
        }
        for v in m.iter_mut() {
            *v /= norm;
        }
        log_scale += ln;
        super::expm::matmul(m, m, n, next);
        std::mem::swap(&mut m, &mut next);
        log_scale *= 2.0;
        k *= 2.0;
    }
    best_log.exp_p()
}

/// How many transitions are kept for one `A`: a communication step `h` computed as
/// `(t + h) - t` takes a few different rounded values as `t` grows, and each must hit the cache.
const SLOTS: usize = 8;

/// How many system matrices keep their transitions: each phase of a hybrid model (a throw has
/// up to four) keeps its own, so that a phase entered again, or a run repeated after a reset,
/// computes none anew.
const SYSTEMS: usize = 4;

/// One system matrix, its spectral radius bound and its transitions.
#[derive(Debug, Clone, Default)]
struct System {
    a: DMatrix<f64>,
    rho: f64,
    slots: Vec<Transition>,
    next: usize,
    /// The slot of the last `get`.
    last: usize,
}

/// Transitions of the system matrices seen recently for the step sizes seen recently, keyed by
/// exact value so that a cached and a recomputed result are bit-identical (the cache never
/// changes results).
#[derive(Debug, Clone, Default)]
pub struct TransitionCache {
    systems: Vec<System>,
    /// The system of the last `select`.
    current: Option<usize>,
    /// The system replaced next when a new one comes and all are taken.
    next: usize,
    misses: u64,
}

impl TransitionCache {
    /// Forgets everything (the next `select` recomputes).
    pub fn clear(&mut self) {
        self.systems.clear();
        self.current = None;
        self.next = 0;
    }

    /// Makes `a` the current matrix, with the transitions kept for it if it was seen recently.
    pub fn select(&mut self, a: &DMatrix<f64>) {
        let same = |s: &System| s.a.shape() == a.shape() && same_bits(s.a.as_slice(), a.as_slice());
        if let Some(i) = self.current
            && same(&self.systems[i])
        {
            return;
        }
        if let Some(i) = self.systems.iter().position(same) {
            self.current = Some(i);
            return;
        }
        let rho = spectral_radius_bound(a);
        if self.systems.len() < SYSTEMS {
            self.systems.push(System {
                a: a.clone(),
                rho,
                ..System::default()
            });
            self.current = Some(self.systems.len() - 1);
            return;
        }
        // All systems taken: the next one in turn takes `a`, its matrices and transition slots
        // written over in place (a slot's NaN step matches no lookup), as a full system's slots
        // are.
        let i = self.next;
        let s = &mut self.systems[i];
        if s.a.shape() == a.shape() {
            s.a.copy_from(a);
        } else {
            s.a = a.clone();
        }
        s.rho = rho;
        for tr in &mut s.slots {
            tr.h = f64::NAN;
        }
        self.next = (i + 1) % SYSTEMS;
        self.current = Some(i);
    }

    /// How many transitions were computed (cache misses) since creation.
    pub fn misses(&self) -> u64 {
        self.misses
    }

    /// Spectral radius bound of the current matrix (infinite before any `select`).
    #[inline]
    pub fn rho(&self) -> f64 {
        self.current.map_or(f64::INFINITY, |i| self.systems[i].rho)
    }

    /// The transition of the current matrix for step `h` (computed on a miss).
    #[inline]
    pub fn get(&mut self, h: f64) -> ModelResult<&Transition> {
        let Some(i) = self.current else {
            return Err("exact propagation: no system matrix selected".into());
        };
        let s = &self.systems[i];
        // The step of the previous call first: a fixed-step host hits it every time.
        if s.slots
            .get(s.last)
            .is_some_and(|tr| tr.h.to_bits() == h.to_bits())
        {
            return Ok(&self.systems[i].slots[s.last]);
        }
        self.find(i, h)
    }

    /// [`TransitionCache::get`] past its first guess.
    #[inline(never)]
    fn find(&mut self, i: usize, h: f64) -> ModelResult<&Transition> {
        let s = &mut self.systems[i];
        let hit = s.slots.iter().position(|tr| tr.h.to_bits() == h.to_bits());
        let k = match hit {
            Some(k) => k,
            None if s.slots.len() < SLOTS => {
                self.misses += 1;
                s.slots.push(transition(&s.a, h)?);
                s.slots.len() - 1
            }
            None => {
                // All slots taken: the next one in turn is computed over in place.
                self.misses += 1;
                let k = s.next;
                transition_into(&s.a, h, &mut s.slots[k])?;
                s.next = (k + 1) % SLOTS;
                k
            }
        };
        s.last = k;
        Ok(&s.slots[k])
    }
}

/// Whether two matrices are equal to the bit (the cache's key: `-0.0` and `0.0` differ, a NaN
/// equals itself), in one branch-free pass.
fn same_bits(x: &[f64], y: &[f64]) -> bool {
    x.len() == y.len()
        && x.iter()
            .zip(y)
            .fold(0u64, |acc, (p, q)| acc | (p.to_bits() ^ q.to_bits()))
            == 0
}

/// The work space of [`Propagation::propagate`], kept so that trial times allocate nothing
/// after the first.
#[derive(Debug, Clone, Default)]
pub struct Propagation {
    tr: Transition,
    c: Vec<f64>,
}

impl Propagation {
    /// The state at `x0` propagated by `h` with a fresh exponential (event location), in this
    /// work space.
    pub fn propagate(
        &mut self,
        a: &DMatrix<f64>,
        b: &DVector<f64>,
        x0: &[f64],
        h: f64,
        out: &mut [f64],
    ) -> ModelResult {
        transition_into(a, h, &mut self.tr)?;
        self.c.resize(out.len(), 0.0);
        mul(&self.tr.psi, b.as_slice(), &mut self.c);
        affine(&self.tr.phi, x0, &self.c, out);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn max_abs_diff(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
        (a - b).amax()
    }

    #[test]
    fn exponential_of_rotation_generator_is_rotation() {
        for &(w, h) in &[(1.0, 0.3), (2.0 * std::f64::consts::PI, 1.0), (50.0, 0.7)] {
            let a = DMatrix::from_row_slice(2, 2, &[0.0, w, -w, 0.0]);
            let tr = transition(&a, h).unwrap();
            let (s, c) = (w * h).sin_cos_p();
            let phi = DMatrix::from_row_slice(2, 2, &[c, s, -s, c]);
            // ∫₀ʰ e^{As} ds = [[sin, 1-cos], [cos-1, sin]] / w
            let psi = DMatrix::from_row_slice(2, 2, &[s, 1.0 - c, c - 1.0, s]) / w;
            let scale = (w * h).max(1.0);
            assert!(max_abs_diff(&tr.phi, &phi) < 1e-15 * scale * 4.0, "w={w}");
            assert!(max_abs_diff(&tr.psi, &psi) < 1e-15 * scale * 4.0, "w={w}");
        }
    }

    #[test]
    fn exponential_of_jordan_block_is_polynomial() {
        // A = λI + N with N the 3x3 shift: e^{Ah} = e^{λh}(I + hN + h²N²/2).
        let l = -0.7;
        let h = 1.3;
        let a = DMatrix::from_row_slice(3, 3, &[l, 1.0, 0.0, 0.0, l, 1.0, 0.0, 0.0, l]);
        let tr = transition(&a, h).unwrap();
        let e = (l * h).exp_p();
        let phi = DMatrix::from_row_slice(
            3,
            3,
            &[e, h * e, h * h / 2.0 * e, 0.0, e, h * e, 0.0, 0.0, e],
        );
        assert!(max_abs_diff(&tr.phi, &phi) < 1e-15);
        // Nilpotent case (λ = 0): Ψ = hI + h²N/2 + h³N²/6 exactly.
        let a0 = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        let tr0 = transition(&a0, h).unwrap();
        let psi = DMatrix::from_row_slice(
            3,
            3,
            &[
                h,
                h * h / 2.0,
                h * h * h / 6.0,
                0.0,
                h,
                h * h / 2.0,
                0.0,
                0.0,
                h,
            ],
        );
        assert!(max_abs_diff(&tr0.psi, &psi) < 1e-15);
    }

    #[test]
    fn non_finite_input_is_an_error() {
        let a = DMatrix::from_row_slice(1, 1, &[f64::NAN]);
        assert!(transition(&a, 1.0).is_err());
        let a = DMatrix::from_row_slice(1, 1, &[1.0]);
        assert!(transition(&a, f64::INFINITY).is_err());
        assert!(transition(&a, 1000.0).is_err()); // e^1000 overflows
    }

    #[test]
    fn spectral_radius_bound_is_tight_enough() {
        let nil = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        assert_eq!(spectral_radius_bound(&nil), 0.0);
        // Oscillator with badly scaled states: ω = 1000, rows of very different magnitude.
        let k = 1e6;
        let osc = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -k, -10.0]);
        let rho = spectral_radius_bound(&osc);
        assert!((1000.0..1000.0 * 1.5).contains(&rho), "rho = {rho}");
        let diag = DMatrix::from_row_slice(2, 2, &[-3.0, 0.0, 0.0, 2.0]);
        assert!((spectral_radius_bound(&diag) - 3.0).abs() < 1e-12);
    }

    #[test]
    fn cache_hits_are_bit_identical_and_a_change_is_seen() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.1]);
        let mut cache = TransitionCache::default();
        cache.select(&a);
        let first = cache.get(0.01).unwrap().phi.clone();
        for i in 0..20 {
            cache.get(0.01 + f64::from(i) * 1e-3).unwrap();
        }
        assert_eq!(cache.get(0.01).unwrap().phi, first);
        let mut a2 = a.clone();
        a2[(1, 0)] = -5.0;
        cache.select(&a2);
        assert_ne!(cache.get(0.01).unwrap().phi, first);
        assert_eq!(
            cache.get(0.01).unwrap().phi,
            transition(&a2, 0.01).unwrap().phi
        );
    }

    #[test]
    fn each_recent_system_keeps_its_transitions() {
        let systems: Vec<DMatrix<f64>> = (0..SYSTEMS + 1)
            .map(|k| DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0 - k as f64, -0.1]))
            .collect();
        let mut cache = TransitionCache::default();
        assert!(cache.get(0.01).is_err(), "no system selected yet");
        for a in &systems[..SYSTEMS] {
            cache.select(a);
            cache.get(0.01).unwrap();
        }
        assert_eq!(cache.misses(), SYSTEMS as u64);
        // Back and forth between the kept systems: nothing computed anew, each its own.
        for a in systems[..SYSTEMS].iter().rev() {
            cache.select(a);
            assert_eq!(
                cache.get(0.01).unwrap().phi,
                transition(a, 0.01).unwrap().phi
            );
        }
        assert_eq!(cache.misses(), SYSTEMS as u64);
        // One more system replaces the oldest, which is then computed again.
        cache.select(&systems[SYSTEMS]);
        cache.get(0.01).unwrap();
        cache.select(&systems[0]);
        let phi = cache.get(0.01).unwrap().phi.clone();
        assert_eq!(phi, transition(&systems[0], 0.01).unwrap().phi);
        assert_eq!(cache.misses(), SYSTEMS as u64 + 2);
    }

    #[test]
    fn reused_work_space_gives_the_bits_of_a_fresh_one() {
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -40.0, -0.3, 2.0, 0.5, 0.0, -1.0]);
        let b = DVector::from_vec(vec![0.0, 1.5, -0.25]);
        let x0 = [0.1, -0.2, 0.3];
        let bits = |m: &DMatrix<f64>| m.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        // A slot that held another step (and one that failed) computed over in place.
        let mut tr = transition(&a, 0.37).unwrap();
        assert!(transition_into(&a, f64::INFINITY, &mut tr).is_err());
        assert!(tr.h.is_nan());
        let mut scratch = Propagation::default();
        for h in [1e-3, 0.02, 1e-7, 0.5] {
            transition_into(&a, h, &mut tr).unwrap();
            let fresh = transition(&a, h).unwrap();
            assert_eq!(tr.h.to_bits(), h.to_bits());
            assert_eq!(bits(&tr.phi), bits(&fresh.phi), "h = {h}");
            assert_eq!(bits(&tr.psi), bits(&fresh.psi), "h = {h}");
            let (mut reused, mut once) = ([0.0; 3], [0.0; 3]);
            scratch.propagate(&a, &b, &x0, h, &mut reused).unwrap();
            Propagation::default()
                .propagate(&a, &b, &x0, h, &mut once)
                .unwrap();
            assert_eq!(reused.map(f64::to_bits), once.map(f64::to_bits), "h = {h}");
        }
        // More step sizes than slots: every one, evicted and computed again, is the fresh one.
        let mut cache = TransitionCache::default();
        cache.select(&a);
        for round in 0..3 {
            for k in 1..=2 * SLOTS {
                let h = 1e-3 * k as f64;
                let phi = bits(&cache.get(h).unwrap().phi);
                assert_eq!(
                    phi,
                    bits(&transition(&a, h).unwrap().phi),
                    "round {round}, h = {h}"
                );
            }
        }
        assert_eq!(cache.misses(), 3 * 2 * SLOTS as u64);
    }
}
