//! `Φ(h) = e^{Ah}` and `Ψ(h) = ∫₀ʰ e^{As} ds` together, without the doubled block matrix and
//! without allocating beyond the results: balancing, Taylor series, squaring.
//!
//! - **Balancing.** A diagonal similarity `D⁻¹ A D` with powers of two (exact in floating
//!   point) evens out rows and columns. The models' matrices mix positions and velocities, so
//!   their entries (`k/m`) are far larger than their spectral radius (`√(k/m)`); balanced, the
//!   norm comes close to the spectral radius and the series needs no or few squarings.
//! - **Taylor series** of `X = Ãh/2ˢ` with `‖X‖₁ <= 1/2`: its terms fall at least by half each,
//!   their summed norms stay below `e^{1/2}` while `‖e^X‖ >= e^{-1/2}`, so rounding stays within a
//!   few ulps of the result's size; summation stops when two terms in a row are below rounding.
//!   `Ψ` comes from the same powers (`Ψ = h Σ Xʲ/(j+1)!`): exact for singular `A` (free masses,
//!   integrators), where `A⁻¹(Φ - I)` does not exist, and for defective eigenvalues (the
//!   rigid-body mode, critical damping), where an eigendecomposition would fail.
//! - **Squaring** `s` times: `Φ(2τ) = Φ(τ)²`, `Ψ(2τ) = Ψ(τ) + Φ(τ) Ψ(τ)`.

/// Terms allowed before the series counts as not converging (it converges in about 20).
const MAX_TERMS: usize = 40;
/// Norm of the scaled matrix the series starts from.
const SERIES_NORM: f64 = 0.5;
/// Squarings allowed; beyond, the step is hopeless in double precision anyway.
const MAX_SQUARINGS: i32 = 1100;

/// `(Φ, Ψ)` for `n × n` column-major `a` and step `h` into `phi`, `psi`; `Err` with the reason
/// if the input or the result is not finite or the series does not converge.
pub fn phi_psi(
    a: &[f64],
    n: usize,
    h: f64,
    phi: &mut [f64],
    psi: &mut [f64],
) -> Result<(), String> {
    // The models' sizes with `n` a constant: the loops unroll and the checks fold; the same
    // operations in the same order, so the same bits.
    match n {
        1 => phi_psi_sized(a, 1, h, phi, psi),
        2 => phi_psi_sized(a, 2, h, phi, psi),
        3 => phi_psi_sized(a, 3, h, phi, psi),
        4 => phi_psi_sized(a, 4, h, phi, psi),
        5 => phi_psi_sized(a, 5, h, phi, psi),
        6 => phi_psi_sized(a, 6, h, phi, psi),
        7 => phi_psi_sized(a, 7, h, phi, psi),
        8 => phi_psi_sized(a, 8, h, phi, psi),
        _ => phi_psi_sized(a, n, h, phi, psi),
    }
}

/// [`phi_psi`]'s work, inlined into each of its size branches.
#[inline(always)]
fn phi_psi_sized(
    a: &[f64],
    n: usize,
    h: f64,
    phi: &mut [f64],
    psi: &mut [f64],
) -> Result<(), String> {
    if a.len() != n * n || phi.len() != n * n || psi.len() != n * n {
        return Err(format!("matrix sizes do not match n = {n}"));
    }
    if !h.is_finite() || a.iter().any(|v| !v.is_finite()) {
        return Err(format!("the system matrix or the step ({h}) is not finite"));
    }
    if n == 0 {
        return Ok(());
    }
    // Work space on the stack for up to 8 states (the models'), else on the heap.
    let mut stack = [0.0f64; 3 * 64 + 8];
    let mut heap = Vec::new();
    let space: &mut [f64] = if n <= 8 {
        &mut stack[..3 * n * n + n]
    } else {
        heap.resize(3 * n * n + n, 0.0);
        &mut heap
    };
    let (x, rest) = space.split_at_mut(n * n);
    let (term, rest) = rest.split_at_mut(n * n);
    let (next, d) = rest.split_at_mut(n * n);
    for (xi, &ai) in x.iter_mut().zip(a) {
        *xi = ai * h;
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(format!("the system matrix times the step ({h}) overflows"));
    }
    balance(x, n, d);
    let norm = norm1(x, n);
    // The smallest s with ‖X‖/2ˢ <= SERIES_NORM.
    let mut s = 0;
    let mut scaled = norm;
    while scaled > SERIES_NORM {
        scaled *= 0.5;
        s += 1;
        if s > MAX_SQUARINGS {
            return Err(format!(
                "the step {h} is too long for the system's time scales"
            ));
        }
    }
    // 2^-s in two factors: each stays a normal number for every s up to the limit.
    let (f1, f2) = (0.5f64.powi(s / 2), 0.5f64.powi(s - s / 2));
    for v in x.iter_mut() {
        *v = *v * f1 * f2;
    }
    // Series: term = Xʲ/j!, Φ = Σ term, Ψ/τ = Σ term/(j+1) with τ = h/2ˢ.
    identity(term, n);
    identity(phi, n);
    identity(psi, n);
    let mut quiet = 0;
    let mut converged = false;
    for j in 1..=MAX_TERMS {
        matmul(term, x, n, next);
        let inv = 1.0 / j as f64;
        let inv1 = 1.0 / (j + 1) as f64;
        let mut size = 0.0_f64;
        for (t, &v) in term.iter_mut().zip(next.iter()) {
            *t = v * inv;
            // `f64::max` as one comparison: a NaN term leaves `size` as `max` would.
            let a = t.abs();
            size = if a > size { a } else { size };
        }
        for ((p, q), &t) in phi.iter_mut().zip(psi.iter_mut()).zip(term.iter()) {
            *p += t;
            *q += t * inv1;
        }
        // ‖Φ‖ >= e^{-1/2} > 0.6 entrywise-max over a column sum is at least 0.6 / n.
        quiet = if size <= 0.0625 * f64::EPSILON * 0.6 / n as f64 {
            quiet + 1
        } else {
            0
        };
        if quiet == 2 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(format!(
            "the exponential's series did not converge for step {h}"
        ));
    }
    let tau = h * f1 * f2;
    for q in psi.iter_mut() {
        *q *= tau;
    }
    for _ in 0..s {
        // Ψ ← Ψ + Φ Ψ first, with the old Φ; then Φ ← Φ Φ.
        matmul(phi, psi, n, next);
        for (q, &v) in psi.iter_mut().zip(next.iter()) {
            *q += v;
        }
        matmul(phi, phi, n, next);
        phi.copy_from_slice(next);
        if phi.iter().any(|v| !v.is_finite()) {
            break;
        }
    }
    // Undo the balancing: M = D M̃ D⁻¹, entry (i, j) times d_i / d_j.
    for j in 0..n {
        for i in 0..n {
            let r = d[i] / d[j];
            phi[j * n + i] *= r;
            psi[j * n + i] *= r;
        }
    }
    if phi.iter().chain(psi.iter()).any(|v| !v.is_finite()) {
        return Err(format!(
            "the matrix exponential for step {h} overflows: over so long a step the states are not representable in double precision"
        ));
    }
    Ok(())
}

/// Balances column-major `x` in place by a diagonal similarity of powers of two (so the
/// similarity is exact) until each row and column have comparable norms; the diagonal into `d`.
#[inline]
fn balance(x: &mut [f64], n: usize, d: &mut [f64]) {
    d.fill(1.0);
    for _sweep in 0..64 {
        let mut changed = false;
        for i in 0..n {
            let (mut c, mut r) = (0.0_f64, 0.0_f64);
            for j in 0..n {
                if j != i {
                    c += x[i * n + j].abs(); // column i
                    r += x[j * n + i].abs(); // row i
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            // f = 2^k with c·f ≈ r/f, i.e. f² ≈ r/c; applied only if it lowers c + r clearly.
            let mut f = 1.0_f64;
            let (mut cc, mut rr) = (c, r);
            while cc < rr * 0.5 {
                cc *= 2.0;
                rr *= 0.5;
                f *= 2.0;
            }
            while cc > rr * 2.0 {
                cc *= 0.5;
                rr *= 2.0;
                f *= 0.5;
            }
            if f != 1.0 && cc + rr < 0.95 * (c + r) {
                let nd = d[i] * f;
                if !(nd.is_normal() && (1.0 / nd).is_normal()) {
                    continue;
                }
                d[i] = nd;
                for j in 0..n {
                    x[i * n + j] *= f; // column i times f
                    x[j * n + i] /= f; // row i over f
                }
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
}

/// The 1-norm (largest column sum) of column-major `x`.
#[inline]
fn norm1(x: &[f64], n: usize) -> f64 {
    x.chunks(n.max(1))
        .map(|col| col.iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

#[inline]
fn identity(m: &mut [f64], n: usize) {
    m.fill(0.0);
    for i in 0..n {
        m[i * n + i] = 1.0;
    }
}

/// `out = p q` for column-major `n × n` matrices (`out` distinct from both); fixed sizes (the models have 1 to 8 states)
/// unroll completely, with the same order of additions as the general loop.
#[inline]
pub(crate) fn matmul(p: &[f64], q: &[f64], n: usize, out: &mut [f64]) {
    match n {
        1 => matmul_fixed::<1>(p, q, out),
        2 => matmul_fixed::<2>(p, q, out),
        3 => matmul_fixed::<3>(p, q, out),
        4 => matmul_fixed::<4>(p, q, out),
        5 => matmul_fixed::<5>(p, q, out),
        6 => matmul_fixed::<6>(p, q, out),
        7 => matmul_fixed::<7>(p, q, out),
        8 => matmul_fixed::<8>(p, q, out),
        _ => {
            out.fill(0.0);
            for j in 0..n {
                let oc = &mut out[j * n..(j + 1) * n];
                for k in 0..n {
                    let qkj = q[j * n + k];
                    let pc = &p[k * n..(k + 1) * n];
                    for (o, &pik) in oc.iter_mut().zip(pc) {
                        *o += pik * qkj;
                    }
                }
            }
        }
    }
}

fn matmul_fixed<const N: usize>(p: &[f64], q: &[f64], out: &mut [f64]) {
    let (p, q) = (&p[..N * N], &q[..N * N]);
    let mut acc = [[0.0f64; N]; N];
    for (j, col) in acc.iter_mut().enumerate() {
        for k in 0..N {
            let qkj = q[j * N + k];
            for (i, o) in col.iter_mut().enumerate() {
                *o += p[k * N + i] * qkj;
            }
        }
    }
    for (j, col) in acc.iter().enumerate() {
        out[j * N..(j + 1) * N].copy_from_slice(col);
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nalgebra::DMatrix;

    /// Reference by nalgebra's Padé on the doubled block matrix `[[A, I], [0, 0]]·h`.
    fn reference(a: &DMatrix<f64>, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = a.nrows();
        let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
        m.view_mut((0, 0), (n, n)).copy_from(&(a * h));
        for i in 0..n {
            m[(i, n + i)] = h;
        }
        let e = m.exp();
        (
            e.view((0, 0), (n, n)).into_owned(),
            e.view((0, n), (n, n)).into_owned(),
        )
    }

    fn ours(a: &DMatrix<f64>, h: f64) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = a.nrows();
        let (mut p, mut q) = (vec![0.0; n * n], vec![0.0; n * n]);
        phi_psi(a.as_slice(), n, h, &mut p, &mut q).unwrap();
        (
            DMatrix::from_column_slice(n, n, &p),
            DMatrix::from_column_slice(n, n, &q),
        )
    }

    /// Two masses on a spring with a damper, as in the thrower: a defective zero eigenvalue
    /// (the rigid-body mode) and entries far larger than the spectral radius.
    pub(crate) fn two_masses(k: f64, damping: f64) -> DMatrix<f64> {
        let (ml, mm) = (0.5, 5.0);
        #[rustfmt::skip]
        let rows = [
            0.0, 1.0, 0.0, 0.0,
            -k / ml, -damping / ml, k / ml, damping / ml,
            0.0, 0.0, 0.0, 1.0,
            k / mm, damping / mm, -k / mm, -damping / mm,
        ];
        DMatrix::from_row_slice(4, 4, &rows)
    }

    /// Entrywise error against the reference, relative to the size of the entry's row and
    /// column in the reference (entries of a badly scaled system span many decades).
    fn rel_err(got: &DMatrix<f64>, want: &DMatrix<f64>) -> f64 {
        let n = want.nrows();
        let mut worst = 0.0_f64;
        for i in 0..n {
            for j in 0..n {
                let scale = (want.row(i).amax() * want.column(j).amax())
                    .sqrt()
                    .max(want[(i, j)].abs());
                if scale > 0.0 {
                    worst = worst.max((got[(i, j)] - want[(i, j)]).abs() / scale);
                }
            }
        }
        worst
    }

    #[test]
    fn agrees_with_pade_on_the_block_matrix() {
        let ml_mm = 0.5 * 5.0 / 5.5_f64;
        let cases: Vec<(DMatrix<f64>, &str)> = vec![
            (two_masses(10.0, 0.0), "soft spring"),
            (two_masses(2693.0, 0.0), "default spring"),
            (two_masses(1e5, 0.0), "stiff spring"),
            (two_masses(2693.0, 200.0), "damped"),
            (
                two_masses(2693.0, 2.0 * (2693.0 * ml_mm).sqrt()),
                "critically damped",
            ),
            (
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
                "double integrator",
            ),
            (
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1e6, -10.0]),
                "badly scaled oscillator",
            ),
            (DMatrix::from_row_slice(1, 1, &[-3.0]), "scalar decay"),
            (DMatrix::zeros(3, 3), "zero"),
        ];
        for (a, what) in &cases {
            for h in [1e-6, 1e-3, 1e-2, 0.1, 0.5] {
                let (p, q) = ours(a, h);
                let (pr, qr) = reference(a, h);
                let (ep, eq) = (rel_err(&p, &pr), rel_err(&q, &qr));
                assert!(
                    ep < 1e-12 && eq < 1e-12,
                    "{what}, h = {h}: Φ error {ep:e}, Ψ error {eq:e}"
                );
            }
        }
    }

    #[test]
    fn singular_and_nilpotent_cases_are_exact() {
        // Double integrator: Φ = [[1, h], [0, 1]], Ψ = [[h, h²/2], [0, h]].
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let h = 0.125;
        let (p, q) = ours(&a, h);
        assert_eq!(p, DMatrix::from_row_slice(2, 2, &[1.0, h, 0.0, 1.0]));
        assert_eq!(q, DMatrix::from_row_slice(2, 2, &[h, h * h / 2.0, 0.0, h]));
    }

    #[test]
    fn bad_input_is_an_error() {
        let (mut p, mut q) = (vec![0.0; 4], vec![0.0; 4]);
        let a = [0.0, 1.0, -1.0, 0.0];
        assert!(phi_psi(&a, 2, f64::NAN, &mut p, &mut q).is_err());
        assert!(phi_psi(&[f64::INFINITY, 0.0, 0.0, 0.0], 2, 1.0, &mut p, &mut q).is_err());
        assert!(phi_psi(&a, 3, 1.0, &mut p, &mut q).is_err());
        // A mode growing like e^{1000 h} for h = 10: overflow, reported.
        let grow = [1000.0, 0.0, 0.0, -1.0];
        let e = phi_psi(&grow, 2, 10.0, &mut p, &mut q).unwrap_err();
        assert!(e.contains("overflows"), "{e}");
        // And a huge but finite step of a stable system is bounded work and finite.
        let stable = [-1.0, 0.0, 0.0, -2.0];
        phi_psi(&stable, 2, 1e300, &mut p, &mut q).unwrap();
        assert!(p.iter().chain(&q).all(|v| v.is_finite()));
    }
}
