//! The importer against an FMU nobody in this project exported: the C model in tests/c_fmu,
//! whose forward-Euler recurrence x_{n+1} = (1 - k h) x_n is known exactly.

use super::{Context, Row};
use crate::c_fmu;
use crate::import::{Fmu, InstanceOptions};
use crate::simulate::{SimulationOptions, simulate};

pub const NAME: &str = "importer: C FMU (Dahlquist)";

pub fn run(ctx: &Context) -> Result<Vec<Row>, String> {
    let dir = ctx.scratch.join("c_fmu");
    let path = c_fmu::build_dahlquist(&dir, "Dahlquist.fmu", &c_fmu::Variant::default())?;
    let fmu = Fmu::open(&path).map_err(|e| e.to_string())?;
    let (k, h, n) = (2.5, 0.01, 100usize);
    let result = simulate(
        &fmu,
        &SimulationOptions {
            stop: h * n as f64,
            step: h,
            set: vec![("k".into(), k.to_string())],
            ..SimulationOptions::default()
        },
    )?;
    let x_fmu = result.last("x").ok_or("no column x")?;
    let x_ref = (1.0 - k * h).powi(n as i32);
    let steps = result.last("steps").ok_or("no column steps")?;
    let mut rows = vec![
        Row::relative(
            NAME,
            "x(1) after 100 Euler steps (relative)",
            x_fmu,
            x_ref,
            1e-12,
        ),
        Row::absolute(NAME, "steps counted", steps, n as f64, 0.0),
    ];

    // State saved after 50 steps and restored after 100 continues as from step 50.
    let mut inst = fmu
        .instantiate("state", InstanceOptions::default())
        .map_err(|e| e.to_string())?;
    let e = |e: crate::import::ImportError| e.to_string();
    inst.set_real(&[0], &[k]).map_err(e)?;
    inst.enter_initialization_mode().map_err(e)?;
    inst.exit_initialization_mode().map_err(e)?;
    for i in 0..50 {
        inst.do_step(i as f64 * h, h, false).map_err(e)?;
    }
    let state = inst.get_fmu_state().map_err(e)?;
    let bytes = inst.serialize_fmu_state(&state).map_err(e)?;
    for i in 50..100 {
        inst.do_step(i as f64 * h, h, false).map_err(e)?;
    }
    let restored = inst.deserialize_fmu_state(&bytes).map_err(e)?;
    inst.set_fmu_state(&restored).map_err(e)?;
    let x50 = inst.get_real(&[2]).map_err(e)?[0];
    rows.push(Row::relative(
        NAME,
        "x after restoring the serialized state of step 50 (relative)",
        x50,
        (1.0 - k * h).powi(50),
        1e-12,
    ));
    inst.free_fmu_state(state).map_err(e)?;
    inst.free_fmu_state(restored).map_err(e)?;
    Ok(rows)
}
