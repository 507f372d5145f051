//! Directional and adjoint derivatives: products with the model's exact Jacobian.

use super::{Call, Instance};
use crate::log::Status;
use crate::model::Model;
use nalgebra::DMatrix;

/// What a derivative call's unknown is: the derivative of state `i` (a row of the model's
/// Jacobian) or state `i` itself (a unit row).
#[derive(Debug, Clone, Copy)]
enum JacobianRow {
    Derivative(usize),
    State(usize),
}

/// The selection of a derivative call and the model's Jacobian it selects from.
struct JacobianParts {
    rows: Vec<JacobianRow>,
    /// Column of each known: `0..n` a state, `n..` a Real input.
    cols: Vec<usize>,
    dfdx: DMatrix<f64>,
    dfdu: DMatrix<f64>,
}

/// Which product of a derivative call: `J seed` or `J^T seed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Product {
    Directional,
    Adjoint,
}

impl<M: Model> Instance<M> {
    /// `dv_unknown = J dv_known` for unknowns among the state derivatives and the state
    /// variables, knowns among the states and the Real inputs, with the model's exact Jacobian.
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        self.jacobian_product(Product::Directional, unknowns, knowns, seed, out)
    }

    /// FMI 3.0 `fmi3GetAdjointDerivative`: `out = J^T seed`, the transpose product with the
    /// Jacobian of [`Instance::directional_derivative`] (rows: the unknowns, columns: the
    /// knowns), so `out[j] = sum_i seed[i] J[i][j]`; `seed` has one value per unknown and `out`
    /// one per known.
    pub fn adjoint_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        self.jacobian_product(Product::Adjoint, unknowns, knowns, seed, out)
    }

    /// The one Jacobian product of both derivative calls, after the state, capability and
    /// argument checks; a result returned with OK is finite.
    fn jacobian_product(
        &mut self,
        product: Product,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
    ) -> Status {
        let (id, flag, provided) = match product {
            Product::Directional => (
                Call::GetDirectionalDerivative,
                "providesDirectionalDerivative",
                "directional derivatives",
            ),
            Product::Adjoint => (
                Call::GetAdjointDerivative,
                "providesAdjointDerivatives",
                "derivatives",
            ),
        };
        let call = self.name_of(id);
        let (seed_side, out_side) = match product {
            Product::Directional => (("knowns", knowns), ("unknowns", unknowns)),
            Product::Adjoint => (("unknowns", unknowns), ("knowns", knowns)),
        };
        let checked = self
            .require_derivatives(id, flag)
            .and_then(|()| self.check_seed(call, seed_side, out_side, seed, out))
            .and_then(|()| self.jacobian(call, unknowns, knowns, provided));
        let jac = match checked {
            Ok(j) => j,
            Err(s) => return s,
        };
        match product {
            Product::Directional => {
                for (r, o) in out.iter_mut().enumerate() {
                    *o = (0..knowns.len()).map(|k| jac[(r, k)] * seed[k]).sum();
                }
            }
            Product::Adjoint => {
                for (k, o) in out.iter_mut().enumerate() {
                    *o = (0..unknowns.len()).map(|r| seed[r] * jac[(r, k)]).sum();
                }
            }
        }
        if let Err(s) = self.check_finite_result(call, "result", out) {
            return s;
        }
        self.trace(|| {
            format!(
                "{call}: {} unknowns, {} knowns",
                unknowns.len(),
                knowns.len()
            )
        });
        Status::Ok
    }

    /// The Jacobian `d unknowns / d knowns` (rows: unknowns, columns: knowns) for unknowns
    /// among the state derivatives and the states and knowns among the states and the Real
    /// inputs, from [`Model::jacobian`]; `provided` says in the message for a wrong unknown
    /// what the call provides.
    fn jacobian(
        &mut self,
        call: &str,
        unknowns: &[u32],
        knowns: &[u32],
        provided: &str,
    ) -> Result<DMatrix<f64>, Status> {
        let parts = self.jacobian_parts(call, unknowns, knowns, provided)?;
        let n = M::N_STATES;
        let mut jac = DMatrix::zeros(unknowns.len(), knowns.len());
        for (r, row) in parts.rows.iter().enumerate() {
            for (k, &c) in parts.cols.iter().enumerate() {
                jac[(r, k)] = match *row {
                    JacobianRow::Derivative(i) if c < n => parts.dfdx[(i, c)],
                    JacobianRow::Derivative(i) => parts.dfdu[(i, c - n)],
                    JacobianRow::State(i) => f64::from(u8::from(c == i)),
                };
            }
        }
        Ok(jac)
    }

    /// A derivative or Jacobian product returned with OK must be finite (extreme states, inputs
    /// or seeds can overflow it); `what` names one element in the message.
    pub(super) fn check_finite_result(
        &mut self,
        call: &str,
        what: &str,
        out: &[f64],
    ) -> Result<(), Status> {
        match out.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => {
                let status = self.non_finite_status();
                Err(self.fail(
                    status,
                    format!(
                        "{call}: {what} {i} is not finite ({}) at t = {}: the states, inputs, parameters \
                         or seed are outside the range the model can compute with",
                        out[i], self.core.time
                    ),
                ))
            }
        }
    }

    /// The lifecycle and capability check of the derivative calls; `flag` names the
    /// capability attribute in the message.
    fn require_derivatives(&mut self, call: Call, flag: &str) -> Result<(), Status> {
        self.require(call)?;
        if !M::INFO.capabilities.provides_directional_derivative {
            let call = self.name_of(call);
            return Err(self.fail(
                Status::Error,
                format!("{call} is not supported: {flag} is false"),
            ));
        }
        Ok(())
    }

    /// The seed has one finite value per `seed_side` variable, the result one slot per
    /// `out_side` variable (knowns and unknowns, the other way round for the adjoint).
    fn check_seed(
        &mut self,
        call: &str,
        seed_side: (&str, &[u32]),
        out_side: (&str, &[u32]),
        seed: &[f64],
        out: &[f64],
    ) -> Result<(), Status> {
        let ((seed_name, seed_vrs), (out_name, out_vrs)) = (seed_side, out_side);
        if seed_vrs.len() != seed.len() || out_vrs.len() != out.len() {
            return Err(self.fail(
                Status::Error,
                format!(
                    "{call}: {} {seed_name} with {} seed values, {} {out_name} with {} result values",
                    seed_vrs.len(),
                    seed.len(),
                    out_vrs.len(),
                    out.len()
                ),
            ));
        }
        if let Some(i) = seed.iter().position(|v| !v.is_finite()) {
            return Err(self.fail(
                Status::Error,
                format!("{call}: seed value {i} is not finite ({})", seed[i]),
            ));
        }
        Ok(())
    }

    /// What a derivative call multiplies with: the rows and columns the unknowns and knowns
    /// select, and the model's full Jacobian at the current state. `provided` says in the
    /// message for a wrong unknown what the call provides.
    fn jacobian_parts(
        &mut self,
        call: &str,
        unknowns: &[u32],
        knowns: &[u32],
        provided: &str,
    ) -> Result<JacobianParts, Status> {
        let n = M::N_STATES;
        let describe = |this: &Self, vr: u32| {
            if (vr as usize) < this.layout.n_total() {
                this.var_name(vr)
            } else {
                format!("value reference {vr}")
            }
        };
        // Columns: 0..n states, n.. Real inputs.
        let mut cols = Vec::with_capacity(knowns.len());
        for &vr in knowns {
            match self
                .layout
                .state_of(vr)
                .or_else(|| self.layout.input_of(vr).map(|j| n + j))
            {
                Some(c) => cols.push(c),
                None => {
                    let what = describe(self, vr);
                    return Err(self.fail(
                        Status::Error,
                        format!(
                            "{call}: known {what} is neither a continuous state nor a Real input"
                        ),
                    ));
                }
            }
        }
        let mut rows = Vec::with_capacity(unknowns.len());
        for &vr in unknowns {
            match (self.layout.derivative_of(vr), self.layout.state_of(vr)) {
                (Some(i), _) => rows.push(JacobianRow::Derivative(i)),
                (None, Some(i)) => rows.push(JacobianRow::State(i)),
                (None, None) => {
                    let what = describe(self, vr);
                    return Err(self.fail(
                        Status::Error,
                        format!("{call}: unknown {what} is neither a state derivative nor a state; {provided} are provided for those"),
                    ));
                }
            }
        }
        self.prepare_read(call)?;
        let m = self.layout.real_inputs.len();
        let mut dfdx = DMatrix::zeros(n, n);
        let mut dfdu = DMatrix::zeros(n, m);
        let mut x = vec![0.0; n];
        self.core.model.states(&mut x);
        if !self
            .core
            .model
            .jacobian(self.core.time, &x, &mut dfdx, &mut dfdu)
        {
            return Err(self.fail(
                Status::Error,
                format!("{call}: the model provides no Jacobian here"),
            ));
        }
        Ok(JacobianParts {
            rows,
            cols,
            dfdx,
            dfdu,
        })
    }
}
