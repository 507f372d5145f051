//! The co-simulation master on systems of C test FMUs, against closed forms of the exchanged
//! forward-Euler recurrences.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use harness::c_fmu::{Variant, build_dahlquist};
use harness::results::ResultTable;

mod common;

fn setup(test: &str) -> PathBuf {
    let dir = common::scratch("cosim", test);
    build_dahlquist(&dir, "Dahlquist.fmu", &Variant::default()).unwrap();
    dir
}

fn run(dir: &Path, toml: &str) -> Result<ResultTable, String> {
    common::run_system(dir, toml)
}

const TWO: &str = r#"
[experiment]
stop = 1.0
step = 0.05
algorithm = "ALGO"

[[fmu]]
name = "a"
path = "Dahlquist.fmu"
parameters = { k = 2.0 }

[[fmu]]
name = "b"
path = "Dahlquist.fmu"
parameters = { k = 0 }

[[connection]]
from = "a.x"
to = "b.u"
"#;

#[test]
fn jacobi_feeds_the_previous_communication_point() {
    let dir = setup("jacobi");
    let t = run(&dir, &TWO.replace("ALGO", "jacobi")).unwrap();
    let (k, h, n) = (2.0, 0.05, 20);
    let q: f64 = 1.0 - k * h;
    // b.x_N = 1 + h * sum_{i=0}^{N-1} q^i
    let expected = 1.0 + h * (1.0 - q.powi(n)) / (1.0 - q);
    let got = t.last("b.x").unwrap();
    assert!((got - expected).abs() < 1e-13, "{got} vs {expected}");
    assert!((t.last("a.x").unwrap() - q.powi(n)).abs() < 1e-14);
    assert_eq!(t.time.len(), n as usize + 1);
    assert!(t.names.contains(&"a.steps".to_string()));
}

#[test]
fn gauss_seidel_feeds_the_value_just_computed() {
    let dir = setup("gs");
    let t = run(&dir, &TWO.replace("ALGO", "gauss-seidel")).unwrap();
    let (k, h, n) = (2.0, 0.05, 20);
    let q: f64 = 1.0 - k * h;
    // b.x_N = 1 + h * sum_{i=1}^{N} q^i
    let expected = 1.0 + h * q * (1.0 - q.powi(n)) / (1.0 - q);
    let got = t.last("b.x").unwrap();
    assert!((got - expected).abs() < 1e-13, "{got} vs {expected}");
}

#[test]
fn feed_through_chains_act_without_delay_in_any_file_order() {
    let dir = setup("feedthrough");
    std::fs::write(dir.join("ramp.csv"), "time,u\n0,0\n1,1\n").unwrap();
    // Connections listed downstream first; y = 2 u feeds through in every FMU.
    let toml = r#"
        record = ["c.u", "c.x"]
        [experiment]
        stop = 1.0
        step = 0.1
        [[fmu]]
        name = "a"
        path = "Dahlquist.fmu"
        [[fmu]]
        name = "b"
        path = "Dahlquist.fmu"
        [[fmu]]
        name = "c"
        path = "Dahlquist.fmu"
        parameters = { k = 0.0 }
        [[connection]]
        from = "b.y"
        to = "c.u"
        [[connection]]
        from = "a.y"
        to = "b.u"
        [[input]]
        to = "a.u"
        csv = "ramp.csv"
    "#;
    let t = run(&dir, toml).unwrap();
    assert_eq!(t.names, ["c.u", "c.x"]);
    let mut x = 1.0;
    for (i, (time, row)) in t.time.iter().zip(&t.rows).enumerate() {
        // c.u = 2 * b.u = 2 * (2 * a.u) = 4 t at the same communication point.
        assert!(
            (row[0] - 4.0 * time).abs() < 1e-12,
            "t = {time}: c.u = {}",
            row[0]
        );
        assert!((row[1] - x).abs() < 1e-12, "step {i}");
        x += 0.1 * 4.0 * time;
    }
}

#[test]
fn an_algebraic_loop_is_reported() {
    let dir = setup("loop");
    let toml = r#"
        [experiment]
        stop = 1.0
        step = 0.1
        [[fmu]]
        name = "a"
        path = "Dahlquist.fmu"
        [[fmu]]
        name = "b"
        path = "Dahlquist.fmu"
        [[connection]]
        from = "a.y"
        to = "b.u"
        [[connection]]
        from = "b.y"
        to = "a.u"
    "#;
    let e = run(&dir, toml).unwrap_err();
    assert!(e.contains("algebraic loop"), "{e}");
    assert!(e.contains("a.y -> b.u") && e.contains("b.y -> a.u"), "{e}");
    // Through an output without feed-through the same topology is fine.
    assert!(run(&dir, &toml.replace("from = \"a.y\"", "from = \"a.x\"")).is_ok());
}

#[test]
fn announced_event_instants_become_communication_points() {
    let dir = setup("events");
    let toml = r#"
        record = ["a.x"]
        [experiment]
        stop = 1.0
        step = 0.1
        [[fmu]]
        name = "a"
        path = "Dahlquist.fmu"
        parameters = { period = 0.25 }
        events = ["nextEvent"]
    "#;
    let t = run(&dir, toml).unwrap();
    let mut expected: Vec<f64> = (0..=10).map(|i| i as f64 * 0.1).collect();
    expected.extend([0.25, 0.75]);
    expected.sort_by(f64::total_cmp);
    assert_eq!(t.time.len(), expected.len(), "{:?}", t.time);
    for (got, want) in t.time.iter().zip(&expected) {
        assert!((got - want).abs() < 1e-12, "{:?}", t.time);
    }
    // Forward Euler over the uneven steps: x *= (1 - k dt) for each.
    let x: f64 = expected.windows(2).map(|w| 1.0 - (w[1] - w[0])).product();
    assert!((t.last("a.x").unwrap() - x).abs() < 1e-13);
}

#[test]
fn bad_connections_are_reported() {
    let dir = setup("bad");
    let base = TWO.replace("ALGO", "jacobi");
    let e = run(&dir, &base.replace("from = \"a.x\"", "from = \"a.u\"")).unwrap_err();
    assert!(e.contains("'a.u' is not an output"), "{e}");
    let e = run(&dir, &base.replace("to = \"b.u\"", "to = \"b.k\"")).unwrap_err();
    assert!(e.contains("'b.k' is not an input"), "{e}");
    let e = run(&dir, &base.replace("from = \"a.x\"", "from = \"a.steps\"")).unwrap_err();
    assert!(e.contains("Integer cannot drive Real"), "{e}");
    let e = run(&dir, &base.replace("from = \"a.x\"", "from = \"z.x\"")).unwrap_err();
    assert!(e.contains("no FMU instance named 'z'"), "{e}");
    let e = run(
        &dir,
        &base.replace("parameters = { k = 0 }", "parameters = { kk = 0 }"),
    )
    .unwrap_err();
    assert!(e.contains("no variable 'kk'"), "{e}");
}

#[test]
fn input_file_steps_and_held_changes_become_communication_points() {
    let dir = setup("input-instants");
    // A step at t = 0.33 (a repeated time) and a held input that changes at t = 0.25: neither is
    // on the 0.1 s grid.
    std::fs::write(dir.join("step.csv"), "time,u\n0,0\n0.33,0\n0.33,1\n2,1\n").unwrap();
    std::fs::write(dir.join("held.csv"), "time,u\n0,0\n0.25,2\n").unwrap();
    let toml = r#"
        record = ["a.x", "b.x"]
        [experiment]
        stop = 1.0
        step = 0.1
        [[fmu]]
        name = "a"
        path = "Dahlquist.fmu"
        parameters = { k = 0.0 }
        [[fmu]]
        name = "b"
        path = "Dahlquist.fmu"
        parameters = { k = 0.0 }
        [[input]]
        to = "a.u"
        csv = "step.csv"
        [[input]]
        to = "b.u"
        csv = "held.csv"
        interpolation = "hold"
    "#;
    let t = run(&dir, toml).unwrap();
    // x' = u integrates a piecewise-constant u exactly when its changes are communication points.
    assert!((t.last("a.x").unwrap() - (1.0 + 0.67)).abs() < 1e-12);
    assert!((t.last("b.x").unwrap() - (1.0 + 0.75 * 2.0)).abs() < 1e-12);
    for instant in [0.25, 0.33] {
        assert!(
            t.time.iter().any(|&x| (x - instant).abs() < 1e-15),
            "no communication point at {instant}: {:?}",
            t.time
        );
    }
    assert_eq!(t.time.len(), 11 + 2);
}
