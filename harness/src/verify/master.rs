//! The co-simulation master on two connected C FMUs: with Jacobi exchange the second one
//! integrates the first one's output of the previous communication point, a geometric sum.

use super::{Context, Row};
use crate::c_fmu;
use crate::cosim::{SystemFile, cosimulate};

pub const NAME: &str = "master: two C FMUs, Jacobi";

pub fn run(ctx: &Context) -> Result<Vec<Row>, String> {
    let dir = ctx.scratch.join("master");
    c_fmu::build_dahlquist(&dir, "Dahlquist.fmu", &c_fmu::Variant::default())?;
    let (k, h, n) = (3.0, 0.01, 200);
    let toml = format!(
        "[experiment]\nstop = {}\nstep = {h}\n\
         [[fmu]]\nname = \"a\"\npath = \"Dahlquist.fmu\"\nparameters = {{ k = {k:?} }}\n\
         [[fmu]]\nname = \"b\"\npath = \"Dahlquist.fmu\"\nparameters = {{ k = 0.0 }}\n\
         [[connection]]\nfrom = \"a.x\"\nto = \"b.u\"\n",
        h * n as f64
    );
    let system = SystemFile::parse(&toml, &dir)?;
    let table = cosimulate(&system)?;
    let q: f64 = 1.0 - k * h;
    let reference = 1.0 + h * (1.0 - q.powi(n)) / (1.0 - q);
    let got = table.last("b.x").ok_or("no column b.x")?;
    Ok(vec![Row::relative(
        NAME,
        "b.x(2 s) = 1 + h sum q^i (relative)",
        got,
        reference,
        1e-12,
    )])
}
