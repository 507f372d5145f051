//! A small model for the description, documentation and packaging tests: a mass on a spring
//! and damper pushed by an input force, with one parameter of each type.

use crate::model::*;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

pub static SOURCE: EnumType = EnumType {
    name: "Source",
    description: "What drives the mass",
    items: &[
        ("force", 1, "The input force acts on the mass"),
        (
            "velocity",
            2,
            "The input is the velocity <of the base> & \"quoted\"",
        ),
    ],
};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Demo {
    pub mass: f64,
    pub stiffness: f64,
    pub damping: f64,
    pub gap: f64,
    pub source: i32,
    pub limited: bool,
    pub n_cycles: i32,
    pub omega: f64,
    pub force: f64,
    pub enable: bool,
    pub x: f64,
    pub v: f64,
    pub f_spring: f64,
    pub phase: i32,
    pub energy: f64,
}

impl Default for Demo {
    fn default() -> Self {
        Demo {
            mass: 2.5,
            stiffness: 1000.0,
            damping: 0.1,
            gap: 1e-10,
            source: 2,
            limited: true,
            n_cycles: 3,
            omega: 0.0,
            force: -12.5,
            enable: false,
            x: 0.0,
            v: 0.0,
            f_spring: 0.0,
            phase: 0,
            energy: 0.0,
        }
    }
}

impl Model for Demo {
    const INFO: ModelInfo = ModelInfo {
        name: "Demo",
        description: "Mass-spring-damper <test> & \"model\"",
        author: "elastic-fmu developers",
        version: "0.1.0",
        default_experiment: DefaultExperiment::new(0.0, 2.0, 1e-9, 1e-3),
        capabilities: Capabilities::DEFAULT,
    };
    const N_STATES: usize = 2;
    const N_EVENT_INDICATORS: usize = 1;

    fn variables() -> Vec<Var<Self>> {
        vec![
            Var::parameter("mass", "Moving mass", |m: &mut Demo| &mut m.mass)
                .unit("kg")
                .min(0.0)
                .nominal(1.0),
            Var::parameter("stiffness", "Spring rate", |m: &mut Demo| &mut m.stiffness)
                .unit("N/m")
                .min(0.0)
                .max(1e6),
            Var::parameter("damping", "Damper rate", |m: &mut Demo| &mut m.damping)
                .unit("N.s/m")
                .tunable(),
            Var::parameter("gap", "Contact gap", |m: &mut Demo| &mut m.gap).unit("m"),
            Var::parameter("source", "What drives the mass", |m: &mut Demo| {
                &mut m.source
            })
            .enumeration(&SOURCE),
            Var::parameter("limited", "Velocity limit on", |m: &mut Demo| {
                &mut m.limited
            }),
            Var::parameter("n_cycles", "Cycles to run", |m: &mut Demo| &mut m.n_cycles)
                .min(1.0)
                .max(10.0),
            Var::calculated_parameter("omega", "Natural frequency", |m: &mut Demo| &mut m.omega)
                .unit("rad/s"),
            Var::input("force", "Applied force", |m: &mut Demo| &mut m.force)
                .unit("N")
                .min(-100.0)
                .max(100.0),
            Var::input("enable", "Force enabled", |m: &mut Demo| &mut m.enable),
            Var::output("x", "Position", |m: &mut Demo| &mut m.x)
                .state(0)
                .unit("m")
                .depends_on(&[]),
            Var::output("v", "Velocity", |m: &mut Demo| &mut m.v)
                .state(1)
                .unit("m/s"),
            Var::output("f_spring", "Spring force", |m: &mut Demo| &mut m.f_spring)
                .unit("N")
                .depends_on(&["force", "enable"]),
            Var::output("phase", "Current phase", |m: &mut Demo| &mut m.phase),
            Var::local("energy", "Stored energy", |m: &mut Demo| &mut m.energy).unit("J"),
        ]
    }

    fn initialize(&mut self, _ctx: &mut Context) -> ModelResult {
        self.omega = (self.stiffness / self.mass).sqrt();
        Ok(())
    }

    fn states(&self, x: &mut [f64]) {
        x.copy_from_slice(&[self.x, self.v]);
    }

    fn set_states(&mut self, x: &[f64]) {
        self.x = x[0];
        self.v = x[1];
    }

    fn derivatives(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = (self.force - self.stiffness * x[0] - self.damping * x[1]) / self.mass;
    }

    fn linear(&self, a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
        a[(0, 1)] = 1.0;
        a[(1, 0)] = -self.stiffness / self.mass;
        a[(1, 1)] = -self.damping / self.mass;
        b[1] = self.force / self.mass;
        true
    }

    fn outputs(&mut self, _t: f64) {
        self.f_spring = self.stiffness * self.x;
        self.energy = 0.5 * self.stiffness * self.x * self.x + 0.5 * self.mass * self.v * self.v;
    }
}
