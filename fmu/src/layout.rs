//! Where the continuous states, their derivatives and the Real inputs sit among the value
//! references: shared by the description writers and the instances of every FMI layer.
//!
//! The model declares its variables; the states are some of its Real outputs or locals (named
//! by [`crate::Model::STATE_NAMES`]). The derivatives are not fields of the model: they are
//! generated variables `der(<state>)` appended after the declared ones, so value reference
//! `n_declared + i` is the derivative of state `i`, computed on demand.

use crate::model::{Access, Causality, Var, Variability};

/// Value-reference layout of a model's continuous part.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// Number of declared variables (the first generated value reference).
    pub n_declared: usize,
    /// Value reference of the variable showing each state.
    pub state_vrs: Vec<u32>,
    /// Value references of the Real inputs, in declaration order (columns of `dfdu`).
    pub real_inputs: Vec<u32>,
    /// Value references of the Real outputs, in declaration order (checked finite whenever
    /// the outputs are computed).
    pub real_outputs: Vec<u32>,
}

impl Layout {
    /// The layout of `vars` with states `state_names`, or why the declaration is unusable.
    pub fn new<M>(vars: &[Var<M>], state_names: &[&str]) -> Result<Layout, String> {
        let mut state_vrs = Vec::with_capacity(state_names.len());
        for name in state_names {
            let Some(i) = vars.iter().position(|v| v.name == *name) else {
                return Err(format!(
                    "state {name:?}: no variable of that name is declared"
                ));
            };
            let v = &vars[i];
            let usable = matches!(v.access, Access::Real(_))
                && matches!(v.causality, Causality::Output | Causality::Local)
                && v.variability == Variability::Continuous;
            if !usable {
                return Err(format!(
                    "state {name:?}: must be a continuous Real output or local variable"
                ));
            }
            let vr = u32::try_from(i).map_err(|_| format!("state {name:?}: index overflow"))?;
            if state_vrs.contains(&vr) {
                return Err(format!("state {name:?}: listed twice"));
            }
            state_vrs.push(vr);
        }
        let reals_of = |causality: Causality| -> Vec<u32> {
            vars.iter()
                .enumerate()
                .filter(|(_, v)| v.causality == causality && matches!(v.access, Access::Real(_)))
                .filter_map(|(i, _)| u32::try_from(i).ok())
                .collect()
        };
        Ok(Layout {
            n_declared: vars.len(),
            state_vrs,
            real_inputs: reals_of(Causality::Input),
            real_outputs: reals_of(Causality::Output),
        })
    }

    pub fn n_states(&self) -> usize {
        self.state_vrs.len()
    }

    /// Value reference of the derivative of state `i`.
    pub fn derivative_vr(&self, i: usize) -> u32 {
        // The declaration check keeps n_declared + n_states within u32.
        (self.n_declared + i) as u32
    }

    /// Total number of value references (declared plus generated).
    pub fn n_total(&self) -> usize {
        self.n_declared + self.n_states()
    }

    /// The state index whose derivative has value reference `vr`.
    pub fn derivative_of(&self, vr: u32) -> Option<usize> {
        let i = (vr as usize).checked_sub(self.n_declared)?;
        (i < self.n_states()).then_some(i)
    }

    /// The state index shown by the variable `vr`.
    pub fn state_of(&self, vr: u32) -> Option<usize> {
        self.state_vrs.iter().position(|&s| s == vr)
    }

    /// The column of the Real input `vr` in `dfdu`.
    pub fn input_of(&self, vr: u32) -> Option<usize> {
        self.real_inputs.iter().position(|&s| s == vr)
    }

    /// Name of the generated derivative variable of the state `state_name`.
    pub fn derivative_name(state_name: &str) -> String {
        format!("der({state_name})")
    }
}
