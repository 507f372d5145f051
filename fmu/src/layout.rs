//! Where the continuous states, their derivatives and the Real inputs sit among the value
//! references: shared by the description writers and the instances of every FMI layer.
//!
//! The model declares its variables; the states are some of its Real outputs or locals (those
//! declared with [`crate::Var::state`], in the order of their indices). The derivatives are not
//! fields of the model: they are generated variables `der(<state>)` appended after the declared
//! ones, so value reference `n_declared + i` is the derivative of state `i`, computed on demand.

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
    /// The layout of `vars`, whose states are the variables declared with
    /// [`Var::state`](crate::Var::state), or why the declaration is unusable.
    pub fn new<M>(vars: &[Var<M>]) -> Result<Layout, String> {
        let n_states = vars.iter().filter(|v| v.state.is_some()).count();
        let mut slots: Vec<Option<(u32, &str)>> = vec![None; n_states];
        for (i, v) in vars.iter().enumerate() {
            let Some(k) = v.state else { continue };
            let name = v.name;
            let usable = matches!(v.access, Access::Real(_))
                && matches!(v.causality, Causality::Output | Causality::Local)
                && v.variability == Variability::Continuous;
            if !usable {
                return Err(format!(
                    "variable {name:?} (state {k}): a state must be a continuous Real output or \
                     local variable"
                ));
            }
            let Some(slot) = slots.get_mut(k) else {
                return Err(format!(
                    "variable {name:?}: state index {k} is out of range ({n_states} variables are \
                     declared as states, so the indices are 0 to {})",
                    n_states.saturating_sub(1)
                ));
            };
            if let Some((_, first)) = slot {
                return Err(format!(
                    "variable {name:?}: state {k} is already shown by {first:?}"
                ));
            }
            let vr = u32::try_from(i).map_err(|_| format!("state {name:?}: index overflow"))?;
            *slot = Some((vr, name));
        }
        // n_states distinct indices below n_states: every slot is filled.
        let state_vrs = slots.into_iter().flatten().map(|(vr, _)| vr).collect();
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
