//! The visco-elastic joint (Özparpucu & Haddadin) through its FMUs: `ViscoElasticJoint` against
//! the closed-form response, the connected `OptimalExcitation` + joint system against eq. 40
//! (Table V row 1), and Table V rows 2 and 3 by LP with the optimal profiles replayed through
//! the joint FMU.

use super::runs::*;
use crate::import::Fmu;
use crate::input::InputTable;
use crate::simulate::{SimulationOptions, simulate};
use crate::verify::{Context, Row, Scenario};
use viscoelastic::Source;
use viscoelastic::response::{JointState, constant_input};
use viscoelastic::speed_gain::speed_gain;

pub const NAME: &str = "viscoelastic";

/// The scenario run on the FMI 2.0 and on the FMI 3.0 FMUs.
pub const SCENARIO: Scenario = Scenario { name: NAME, run };

/// The joint FMU against the closed-form response to a held input from a non-zero state.
fn response_rows(fmu: &Fmu) -> Result<Vec<Row>, String> {
    let x0 = JointState {
        q: 0.1,
        dq: -0.5,
        theta: 0.3,
        dtheta: 0.8,
    };
    let u = 0.7;
    let input = InputTable::parse(&format!("time,u\n0,{u:?}\n10,{u:?}\n"))?;
    let mut rows = Vec::new();
    for source in Source::ALL {
        for d in [0.4, 1.0, 2.0] {
            let p = joint(d);
            for step in [0.01, 0.0137] {
                let table = simulate(
                    fmu,
                    &SimulationOptions {
                        start: Some(0.0),
                        stop: 1.0,
                        step,
                        set: vec![
                            ("D_J".into(), format!("{:?}", p.d_j)),
                            ("source".into(), source.value().to_string()),
                            ("q0".into(), format!("{:?}", x0.q)),
                            ("dq0".into(), format!("{:?}", x0.dq)),
                            ("theta0".into(), format!("{:?}", x0.theta)),
                            ("dtheta0".into(), format!("{:?}", x0.dtheta)),
                        ],
                        input: Some(input.clone()),
                        record: Some(
                            ["q", "dq", "theta", "dtheta", "phi"]
                                .map(String::from)
                                .to_vec(),
                        ),
                        ..SimulationOptions::default()
                    },
                )?;
                let mut err: f64 = 0.0;
                for (&t, row) in table.time.iter().zip(&table.rows) {
                    let x = constant_input(&p, source, x0, u, t);
                    let want = [x.q, x.dq, x.theta, x.dtheta, x.phi()];
                    for (got, want) in row.iter().zip(want) {
                        err = err.max((got - want).abs());
                    }
                }
                rows.push(Row::absolute(
                    NAME,
                    &format!(
                        "joint {} D={d} step {step}: max |x - closed form| (q, dq, theta, dtheta, phi; {} points)",
                        source_name(source),
                        table.time.len()
                    ),
                    err,
                    0.0,
                    1e-10,
                ));
            }
        }
    }
    Ok(rows)
}

pub fn run(ctx: &Context) -> Result<Vec<Row>, String> {
    let joint_path = ctx.fmus.join("ViscoElasticJoint.fmu");
    for name in ["ViscoElasticJoint.fmu", "OptimalExcitation.fmu"] {
        if !ctx.fmus.join(name).is_file() {
            return Err(format!(
                "{} is missing (run `harness package`)",
                ctx.fmus.join(name).display()
            ));
        }
    }
    let fmu = Fmu::open(&joint_path).map_err(|e| e.to_string())?;
    let mut rows = response_rows(&fmu)?;

    // Table V row 1: the connected system against eq. 40.
    let mut measured = [[f64::NAN; 4]; 3];
    for (j, &d) in DAMPINGS.iter().enumerate() {
        let exact = speed_gain(OMEGA, d, T_F);
        for step in [0.01, 0.0137] {
            let table = connected(&ctx.root, &ctx.fmus, d, step, true)?;
            let dq = table.last("joint.dq").ok_or("no column joint.dq")?;
            rows.push(Row::relative(
                NAME,
                &format!(
                    "Table V velocity D={d}: joint.dq(t_f) of OptimalExcitation -> joint, step {step}, vs eq. 40 (relative)"
                ),
                dq,
                exact,
                1e-12,
            ));
            measured[0][j] = dq;
        }
    }

    // Table V rows 2 and 3: LP optimum replayed through the joint FMU.
    let intervals = 1000;
    let cases: Vec<(Source, f64)> = [Source::Acceleration, Source::Torque]
        .into_iter()
        .flat_map(|s| DAMPINGS.map(|d| (s, d)))
        .collect();
    let solutions = solve_all(&cases, intervals)?;
    for (&(source, d), sol) in cases.iter().zip(&solutions) {
        let input = InputTable::parse(&step_input_csv(
            &sol.t,
            &joint_input(source, &joint(d), sol),
        ))?;
        let table = replay(&fmu, source, d, intervals, input)?;
        let dq = table.last("dq").ok_or("no column dq")?;
        rows.push(Row::relative(
            NAME,
            &format!(
                "Table V {} D={d}: dq(t_f) of the LP profile (N = {intervals}) through the joint FMU vs LP objective (relative)",
                source_name(source)
            ),
            dq,
            sol.objective,
            1e-9,
        ));
        let i = if source == Source::Acceleration { 1 } else { 2 };
        if let Some(j) = DAMPINGS.iter().position(|&x| x == d) {
            measured[i][j] = dq;
        }
    }

    // Every entry against the printed digits (half a unit of the last digit).
    for (i, source) in Source::ALL.into_iter().enumerate() {
        for (j, &d) in DAMPINGS.iter().enumerate() {
            let (value, what) = printed_reference(source, d, measured[i][j]);
            rows.push(Row::absolute(
                NAME,
                &format!(
                    "Table V {} D={d}: epsilon ({what}) vs printed",
                    source_name(source)
                ),
                value,
                PRINTED[i][j],
                0.005,
            ));
        }
    }
    Ok(rows)
}
