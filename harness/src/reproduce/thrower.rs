//! `harness reproduce thrower`: Fig. 5-9 of Vejdani & Hurst, "Optimal Passive Dynamics for
//! Physical Interaction: Throwing a Mass", by co-simulating `Thrower.fmu` over a log grid of
//! stiffnesses (one instance per throw, through the importer), checked point by point against
//! the closed-form sweep of the `thrower` crate.
//!
//! The driver ([`ThrowerRun`], [`throw_until_released`], [`sweep_fmu`]) is public: the
//! verification scenario, the integration tests and the benchmark use the same code path.

use fmu::math::PortableMath as _;
use std::fmt::Write as _;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use thrower::analytic::Params;
use thrower::sweep::{SweepPoint, log_grid, optimum, sweep};
use thrower::throw::{VelocityLimit, default_horizon};

use super::Context;
use crate::figures::{Figure, Series, write_csv, write_png};
use crate::import::{Fmu, Instance, InstanceOptions, Value};

/// Communication step of the sweeps, s.
pub const SWEEP_STEP: f64 = 1e-3;
/// Stiffness grid of the figures, N/m: 401 log-spaced points (the crate's reference grid).
pub const K_LO: f64 = 10.0;
pub const K_HI: f64 = 1e5;
pub const N_K: usize = 401;
/// Worker threads of the sweeps (the machine has two cores).
pub const THREADS: usize = 2;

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

/// Which load velocity a curve shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Metric {
    /// Load velocity when the motor reaches `l_motor` (eq. 20 at `t_f`: the paper's Fig. 5).
    AtStroke,
    /// Load velocity when the contact force vanishes (the physical throw velocity).
    Release,
}

impl Metric {
    fn of_sample(self, s: &Sample) -> f64 {
        match self {
            Metric::AtStroke => s.v_at_stroke,
            Metric::Release => s.v_release,
        }
    }
    fn of_point(self, p: &SweepPoint) -> f64 {
        match self {
            Metric::AtStroke => p.v_at_stroke,
            Metric::Release => p.v_release,
        }
        .unwrap_or(f64::NAN)
    }
    fn name(self) -> &'static str {
        match self {
            Metric::AtStroke => "at stroke",
            Metric::Release => "release",
        }
    }
}

/// One stiffness sweep: a base setup whose `k` runs over the grid.
struct SweepCase {
    label: &'static str,
    base: Setup,
}

/// The sweeps behind Fig. 5-9 (indices used below).
fn sweep_cases() -> Vec<SweepCase> {
    let a = |b| Setup::paper(K_LO, b);
    vec![
        SweepCase {
            label: "B = 0",
            base: a(0.0),
        },
        SweepCase {
            label: "B = 50",
            base: a(50.0),
        },
        SweepCase {
            label: "B = 0, v_max = 5 sliding",
            base: a(0.0).with_limit(1),
        },
        SweepCase {
            label: "B = 50, v_max = 5 sliding",
            base: a(50.0).with_limit(1),
        },
        SweepCase {
            label: "B = 0, v_max = 5 coast",
            base: a(0.0).with_limit(2),
        },
        SweepCase {
            label: "B = 0, F_max = 500",
            base: a(0.0).with_force(500.0),
        },
        SweepCase {
            label: "B = 0, F_max = 2000",
            base: a(0.0).with_force(2000.0),
        },
        SweepCase {
            label: "B = 0, F_max = 500, v_max = 5 sliding",
            base: a(0.0).with_force(500.0).with_limit(1),
        },
        SweepCase {
            label: "B = 0, F_max = 2000, v_max = 5 sliding",
            base: a(0.0).with_force(2000.0).with_limit(1),
        },
    ]
}

/// The optimum cases printed and compared with the closed form: (sweep index, metric, text).
const OPTIMA: [(usize, Metric, &str); 11] = [
    (0, Metric::AtStroke, "Fig. 5"),
    (0, Metric::Release, "Fig. 5"),
    (1, Metric::AtStroke, "Fig. 5"),
    (1, Metric::Release, "Fig. 5"),
    (2, Metric::Release, "Fig. 7, Fig. 9"),
    (3, Metric::Release, "Fig. 7"),
    (4, Metric::Release, "Fig. 7"),
    (5, Metric::AtStroke, "Fig. 8"),
    (6, Metric::AtStroke, "Fig. 8"),
    (7, Metric::Release, "Fig. 9"),
    (8, Metric::Release, "Fig. 9"),
];

/// Largest relative difference of FMU values from closed-form values over a sweep.
fn worst_relative(fmu: &[f64], reference: &[f64]) -> f64 {
    fmu.iter()
        .zip(reference)
        .map(|(a, r)| (a - r).abs() / r.abs().max(1e-300))
        .fold(
            0.0,
            |w, e| if e.is_nan() { f64::INFINITY } else { w.max(e) },
        )
}

/// Index of the largest finite value.
fn argmax(v: &[f64]) -> usize {
    let mut best = 0;
    for (i, x) in v.iter().enumerate() {
        if *x > v[best] || v[best].is_nan() {
            best = i;
        }
    }
    best
}

/// Relative agreement required between FMU and closed form at every grid point.
const POINTWISE_TOLERANCE: f64 = 1e-9;

fn progress_bar(n: usize) -> ProgressBar {
    let bar = ProgressBar::new(n as u64);
    if let Ok(style) = ProgressStyle::with_template(
        "{msg} [{elapsed_precise}] {wide_bar} {pos}/{len} throws ({per_sec}, eta {eta})",
    ) {
        bar.set_style(style);
    }
    bar.set_message("co-simulating Thrower.fmu");
    bar
}

/// Writes one figure as CSV (first column k) and PNG.
fn figure(
    ctx: &Context,
    stem: &str,
    title: &str,
    y_label: &str,
    ks: &[f64],
    series: Vec<Series>,
) -> Result<(), String> {
    let mut header = vec!["k"];
    let mut columns = vec![ks.to_vec()];
    let names: Vec<String> = series
        .iter()
        .map(|s| {
            s.label
                .chars()
                .map(|c| if c.is_alphanumeric() { c } else { '_' })
                .collect()
        })
        .collect();
    for (s, n) in series.iter().zip(&names) {
        header.push(n);
        columns.push(s.y.clone());
    }
    write_csv(&ctx.figures.join(format!("{stem}.csv")), &header, &columns)?;
    let fig = Figure {
        title: title.into(),
        x_label: "spring stiffness k [N/m]".into(),
        y_label: y_label.into(),
        log_x: true,
        series,
    };
    write_png(&fig, &ctx.figures.join(format!("{stem}.png")))
}

/// Co-simulates every sweep, checks it against the closed form, writes Fig. 5-9 and returns the
/// summary; an FMU value off the closed form, or a co-simulated optimum that disagrees with the
/// closed-form optimum, is an error.
pub fn run(ctx: &Context) -> Result<String, String> {
    let path = ctx.fmus.join("Thrower.fmu");
    let fmu = Fmu::open(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let ks = log_grid(K_LO, K_HI, N_K);
    let cases = sweep_cases();
    let setups: Vec<Setup> = cases
        .iter()
        .flat_map(|c| ks.iter().map(|&k| Setup { k, ..c.base }))
        .collect();
    let bar = progress_bar(setups.len());
    let begin = Instant::now();
    let samples = sweep_fmu(&fmu, &setups, SWEEP_STEP, THREADS, &bar)?;
    let elapsed = begin.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let by_case: Vec<&[Sample]> = samples.chunks(ks.len()).collect();

    let mut out = String::new();
    let _ = writeln!(
        out,
        "co-simulated {} throws ({} sweeps x {} stiffnesses, h = {SWEEP_STEP} s, until released) \
         in {elapsed:.2} s on {THREADS} threads ({:.0} throws/s)",
        samples.len(),
        cases.len(),
        ks.len(),
        samples.len() as f64 / elapsed
    );

    // Closed-form sweeps, point by point.
    let reference: Vec<Vec<SweepPoint>> = cases
        .iter()
        .map(|c| sweep(c.base.params(), &ks, c.base.limit()))
        .collect();
    let mut problems = Vec::new();
    let _ = writeln!(
        out,
        "\nFMU against the closed-form sweep (largest relative difference over the grid):"
    );
    for ((c, fmu_s), cf) in cases.iter().zip(&by_case).zip(&reference) {
        let mut quantities: Vec<(&str, Vec<f64>, Vec<f64>)> = vec![(
            "v_release",
            fmu_s.iter().map(|s| s.v_release).collect(),
            cf.iter().map(|p| p.v_release.unwrap_or(f64::NAN)).collect(),
        )];
        if c.base.velocity_limit == 0 {
            // Without a velocity limit the stroke always ends before the release.
            quantities.push((
                "v_at_stroke",
                fmu_s.iter().map(|s| s.v_at_stroke).collect(),
                cf.iter()
                    .map(|p| p.v_at_stroke.unwrap_or(f64::NAN))
                    .collect(),
            ));
            quantities.push((
                "v_m_max",
                fmu_s.iter().map(|s| s.v_m_max).collect(),
                cf.iter().map(|p| p.v_motor_peak).collect(),
            ));
        }
        let mut line = format!("  {:<40}", c.label);
        for (name, a, r) in &quantities {
            let w = worst_relative(a, r);
            let _ = write!(line, " {name} {w:.1e}");
            if w > POINTWISE_TOLERANCE {
                problems.push(format!("{}: {name} differs by {w:e}", c.label));
            }
        }
        let _ = writeln!(out, "{line}");
    }

    // Optima: the grid maximum of the co-simulation must be the closed form's grid maximum, and
    // the FMU co-simulated at the refined closed-form optimum must reproduce its velocity.
    let _ = writeln!(
        out,
        "\noptimum over the grid (co-simulated) and refined by golden section (closed form, then \
         the FMU co-simulated at that k):"
    );
    let _ = writeln!(
        out,
        "  {:<40} {:<10} {:>9} {:>9} {:>10} {:>10} {:>9} {:>9}",
        "case", "velocity", "k grid", "v grid", "v_m there", "k refined", "v closed", "v FMU"
    );
    let step = (K_HI / K_LO).ln_p() / (ks.len() - 1) as f64;
    for (i, metric, fig) in OPTIMA {
        let c = &cases[i];
        let values: Vec<f64> = by_case[i].iter().map(|s| metric.of_sample(s)).collect();
        let closed: Vec<f64> = reference[i].iter().map(|p| metric.of_point(p)).collect();
        let (j, j_c) = (argmax(&values), argmax(&closed));
        let (k_f, v_f, vm_f) = (ks[j], values[j], by_case[i][j].v_m_max);
        let (k_c, v_c) = optimum(
            c.base.params(),
            c.base.limit(),
            |p| metric.of_point(p),
            K_LO,
            K_HI,
            N_K,
        );
        let at_optimum = throw_until_released(&fmu, &Setup { k: k_c, ..c.base }, SWEEP_STEP)?;
        let v_fc = metric.of_sample(&at_optimum);
        let _ = writeln!(
            out,
            "  {:<40} {:<10} {:>9.0} {:>9.4} {:>10.4} {:>10.0} {:>9.4} {:>9.4}   ({fig})",
            c.label,
            metric.name(),
            k_f,
            v_f,
            vm_f,
            k_c,
            v_c,
            v_fc
        );
        let same_grid_point = j == j_c && (v_f - closed[j]).abs() <= POINTWISE_TOLERANCE * v_f;
        let refined_nearby = (k_f / k_c).ln_p().abs() <= step * (1.0 + 1e-9) && v_c >= v_f;
        let fmu_at_refined = (v_fc - v_c).abs() <= POINTWISE_TOLERANCE * v_c;
        if !(same_grid_point && refined_nearby && fmu_at_refined) {
            problems.push(format!(
                "{} ({}): co-simulated grid optimum k {k_f}, v {v_f}; closed form grid k {}, \
                 refined k {k_c}, v {v_c}; FMU at the refined k {v_fc}",
                c.label,
                metric.name(),
                ks[j_c]
            ));
        }
    }
    let a0 = by_case[0];
    let vm: Vec<f64> = a0.iter().map(|s| -s.v_m_max).collect();
    let j = argmax(&vm);
    let _ = writeln!(
        out,
        "\nB = 0: smallest peak motor velocity {:.3} m/s at k = {:.0} N/m (Fig. 6); rigid \
         connection {:.3} m/s",
        a0[j].v_m_max,
        ks[j],
        Setup::paper(1.0, 0.0).params().rigid_velocity()
    );

    write_figures(ctx, &ks, &by_case)?;
    let _ = writeln!(
        out,
        "\nwrote thrower_fig5_velocity, thrower_fig6_motor_velocity, \
         thrower_fig7_velocity_limit, thrower_fig8_force, thrower_fig9_force_velocity_limit \
         (.csv, .png) into {}",
        ctx.figures.display()
    );
    if problems.is_empty() {
        let _ = writeln!(
            out,
            "every co-simulated value within {POINTWISE_TOLERANCE:e} of the closed form; each \
             co-simulated grid optimum is the closed form's, within one grid step of the refined \
             optimum, where the co-simulated FMU gives the closed-form velocity to \
             {POINTWISE_TOLERANCE:e}"
        );
        Ok(out)
    } else {
        Err(format!(
            "{out}\nthe co-simulation disagrees with the closed form:\n  {}",
            problems.join("\n  ")
        ))
    }
}

fn write_figures(ctx: &Context, ks: &[f64], by_case: &[&[Sample]]) -> Result<(), String> {
    let col = |i: usize, f: fn(&Sample) -> f64| -> Vec<f64> { by_case[i].iter().map(f).collect() };
    let flat = |v: f64| vec![v; ks.len()];
    let s = |label: &str, y: Vec<f64>| Series::new(label, ks.to_vec(), y);
    let v_rigid = Setup::paper(1.0, 0.0).params().rigid_velocity();
    let v_max = Setup::paper(1.0, 0.0).v_max;
    figure(
        ctx,
        "thrower_fig5_velocity",
        "Fig. 5: load velocity vs stiffness (no velocity limit)",
        "load velocity [m/s]",
        ks,
        vec![
            s("B = 0, at stroke", col(0, |x| x.v_at_stroke)),
            s("B = 0, release", col(0, |x| x.v_release)),
            s("B = 50, at stroke", col(1, |x| x.v_at_stroke)),
            s("B = 50, release", col(1, |x| x.v_release)),
            s("rigid connection", flat(v_rigid)).dashed(),
        ],
    )?;
    figure(
        ctx,
        "thrower_fig6_motor_velocity",
        "Fig. 6: peak motor velocity vs stiffness",
        "peak motor velocity v_m_max [m/s]",
        ks,
        vec![
            s("B = 0", col(0, |x| x.v_m_max)),
            s("B = 50", col(1, |x| x.v_m_max)),
            s("rigid connection", flat(v_rigid)).dashed(),
        ],
    )?;
    figure(
        ctx,
        "thrower_fig7_velocity_limit",
        "Fig. 7: release velocity with v_max = 5 m/s",
        "release velocity [m/s]",
        ks,
        vec![
            s("B = 0, sliding", col(2, |x| x.v_release)),
            s("B = 50, sliding", col(3, |x| x.v_release)),
            s("B = 0, coast", col(4, |x| x.v_release)),
            s("stroke limit (rigid)", flat(v_rigid)).dashed(),
            s("2 v_max", flat(2.0 * v_max)).dashed(),
            s("v_max (rigid)", flat(v_max)).dashed(),
        ],
    )?;
    figure(
        ctx,
        "thrower_fig8_force",
        "Fig. 8: effect of F_max (B = 0, no velocity limit)",
        "load velocity at stroke [m/s]",
        ks,
        vec![
            s("F_max = 500 N", col(5, |x| x.v_at_stroke)),
            s("F_max = 1000 N", col(0, |x| x.v_at_stroke)),
            s("F_max = 2000 N", col(6, |x| x.v_at_stroke)),
        ],
    )?;
    figure(
        ctx,
        "thrower_fig9_force_velocity_limit",
        "Fig. 9: effect of F_max with v_max = 5 m/s (B = 0, sliding)",
        "release velocity [m/s]",
        ks,
        vec![
            s("F_max = 500 N", col(7, |x| x.v_release)),
            s("F_max = 1000 N", col(2, |x| x.v_release)),
            s("F_max = 2000 N", col(8, |x| x.v_release)),
        ],
    )?;
    Ok(())
}
