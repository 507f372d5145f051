//! The driver of `Thrower.fmu` through the importer ([`ThrowerRun`], [`throw_until_released`],
//! [`sweep_fmu`]): the verification scenarios, the reproduction, the integration tests and the
//! benchmark throw through the same code path.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::ProgressBar;
use thrower::analytic::Params;
use thrower::throw::{VelocityLimit, default_horizon};

use crate::import::{Fmu, Instance, InstanceOptions, Value};

/// Communication step of the sweeps, s.
pub const SWEEP_STEP: f64 = 1e-3;
/// Stiffness range of the figures' grid, N/m.
pub const K_LO: f64 = 10.0;
pub const K_HI: f64 = 1e5;

/// The parameters one throw sets; the others keep the FMU's defaults (the paper's masses,
/// stroke and spring limit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    pub k: f64,
    pub b: f64,
    pub f_max: f64,
    pub v_max: f64,
    /// The `velocityLimit` enumeration: 0 none, 1 sliding, 2 coast.
    pub velocity_limit: i32,
}

impl Setup {
    /// The paper's Section V values with spring `k`, damper `b` and no velocity limit.
    pub fn paper(k: f64, b: f64) -> Setup {
        let p = Params::paper(k, b);
        Setup {
            k,
            b,
            f_max: p.force,
            v_max: p.v_max,
            velocity_limit: 0,
        }
    }

    pub fn with_limit(self, velocity_limit: i32) -> Setup {
        Setup {
            velocity_limit,
            ..self
        }
    }

    pub fn with_force(self, f_max: f64) -> Setup {
        Setup { f_max, ..self }
    }

    /// The same throw for the closed forms (throttle 1: the force is `F_max`).
    pub fn params(&self) -> Params {
        Params {
            k: self.k,
            b: self.b,
            force: self.f_max,
            v_max: self.v_max,
            ..Params::paper(self.k, self.b)
        }
    }

    pub fn limit(&self) -> VelocityLimit {
        VelocityLimit::from_value(self.velocity_limit).unwrap_or_default()
    }
}

/// Outputs of the FMU at one communication point.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sample {
    pub t: f64,
    pub x_l: f64,
    pub v_l: f64,
    pub x_m: f64,
    pub v_m: f64,
    pub t_stroke: f64,
    pub v_at_stroke: f64,
    pub t_release: f64,
    pub v_release: f64,
    pub v_m_max: f64,
    pub delta_max: f64,
    pub released: bool,
}

const REALS: [&str; 10] = [
    "x_l",
    "v_l",
    "x_m",
    "v_m",
    "t_stroke",
    "v_at_stroke",
    "t_release",
    "v_release",
    "v_m_max",
    "delta_max",
];

/// One initialized Thrower instance, its output value references looked up once.
pub struct ThrowerRun {
    inst: Instance,
    reals: Vec<u32>,
    released: [u32; 1],
    buf: [f64; REALS.len()],
    t: f64,
}

fn text(e: crate::import::ImportError) -> String {
    e.to_string()
}

impl ThrowerRun {
    /// Instantiates `fmu`, sets `setup` and initializes at t = 0.
    pub fn start(fmu: &Fmu, name: &str, setup: &Setup) -> Result<ThrowerRun, String> {
        let mut inst = fmu
            .instantiate(name, InstanceOptions::default())
            .map_err(text)?;
        ThrowerRun::initialize(&mut inst, setup)?;
        let mut reals = Vec::with_capacity(REALS.len());
        for n in REALS {
            reals.push(inst.variable(n).map_err(text)?.value_reference);
        }
        let released = [inst.variable("released").map_err(text)?.value_reference];
        Ok(ThrowerRun {
            inst,
            reals,
            released,
            buf: [0.0; REALS.len()],
            t: 0.0,
        })
    }

    /// Sets the parameters and runs the initialization of a fresh instance.
    pub fn initialize(inst: &mut Instance, setup: &Setup) -> Result<(), String> {
        for (name, v) in [
            ("k", setup.k),
            ("B", setup.b),
            ("F_max", setup.f_max),
            ("v_max", setup.v_max),
        ] {
            inst.set(name, &Value::Real(v)).map_err(text)?;
        }
        inst.set("velocityLimit", &Value::Integer(setup.velocity_limit))
            .map_err(text)?;
        inst.setup_experiment(None, 0.0, None).map_err(text)?;
        inst.enter_initialization_mode().map_err(text)?;
        inst.exit_initialization_mode().map_err(text)?;
        Ok(())
    }

    /// The current communication point.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// One fmi2DoStep from the current time to `t_next`.
    pub fn advance_to(&mut self, t_next: f64) -> Result<(), String> {
        self.inst
            .do_step(self.t, t_next - self.t, true)
            .map_err(text)?;
        self.t = t_next;
        Ok(())
    }

    pub fn released(&mut self) -> Result<bool, String> {
        Ok(self.inst.get_boolean(&self.released).map_err(text)?[0])
    }

    /// Reads every output of [`Sample`].
    pub fn sample(&mut self) -> Result<Sample, String> {
        self.inst
            .get_real_into(&self.reals, &mut self.buf)
            .map_err(text)?;
        let b = self.buf;
        Ok(Sample {
            t: self.t,
            x_l: b[0],
            v_l: b[1],
            x_m: b[2],
            v_m: b[3],
            t_stroke: b[4],
            v_at_stroke: b[5],
            t_release: b[6],
            v_release: b[7],
            v_m_max: b[8],
            delta_max: b[9],
            released: self.released()?,
        })
    }

    /// The instance itself (for state saving and logs).
    pub fn instance(&mut self) -> &mut Instance {
        &mut self.inst
    }

    /// Continues at a known communication point (after restoring a saved state).
    pub fn set_time(&mut self, t: f64) {
        self.t = t;
    }
}

/// Steps `setup` with communication step `h` until the FMU reports `released` (or past the
/// closed form's horizon, then `released` is false) and returns the last sample.
pub fn throw_until_released(fmu: &Fmu, setup: &Setup, h: f64) -> Result<Sample, String> {
    let mut run = ThrowerRun::start(fmu, "throw", setup)?;
    let n_max = (default_horizon(&setup.params()) / h).ceil() as usize + 1;
    for i in 1..=n_max {
        run.advance_to(i as f64 * h)?;
        if run.released()? {
            break;
        }
    }
    run.sample()
}

/// [`throw_until_released`] for every setup, on `threads` threads (work shared through an
/// atomic index), ticking `progress`. Results are in the order of `setups`.
pub fn sweep_fmu(
    fmu: &Fmu,
    setups: &[Setup],
    h: f64,
    threads: usize,
    progress: &ProgressBar,
) -> Result<Vec<Sample>, String> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Sample, String>>>> = Mutex::new(vec![None; setups.len()]);
    std::thread::scope(|scope| {
        for _ in 0..threads.max(1) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(setup) = setups.get(i) else { break };
                    let r = throw_until_released(fmu, setup, h);
                    let failed = r.is_err();
                    if let Ok(mut slot) = results.lock() {
                        slot[i] = Some(r);
                    }
                    progress.inc(1);
                    if failed {
                        // Let the other workers run dry: one error fails the sweep.
                        next.store(setups.len(), Ordering::Relaxed);
                    }
                }
            });
        }
    });
    let results = results
        .into_inner()
        .map_err(|_| "a sweep worker panicked")?;
    results
        .into_iter()
        .zip(setups)
        .map(|(r, s)| match r {
            Some(Ok(sample)) if sample.released => Ok(sample),
            Some(Ok(_)) => Err(format!("throw {s:?} not released within the horizon")),
            Some(Err(e)) => Err(format!("throw {s:?}: {e}")),
            None => Err(format!("throw {s:?} did not run")),
        })
        .collect()
}
