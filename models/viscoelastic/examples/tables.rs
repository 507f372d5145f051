//! Prints Table IV (corrected and as printed) and Table V (eq. 40 for the velocity source, the
//! LP for all three sources at several grid sizes):
//! `cargo run --release -p viscoelastic --example tables`.

use viscoelastic::Source;
use viscoelastic::lp::{Problem, solve};
use viscoelastic::speed_gain::{Switches, speed_gain, table4, table4_printed_underdamped};

fn main() -> Result<(), String> {
    println!("Table IV, corrected (n = 0, 1, 2, 5, infinity); printed in brackets for 0 < D < 1");
    for d in [0.0, 0.2, 0.4, 0.6, 0.7, 0.8, 0.9, 1.0, 1.5, 2.0] {
        print!("D = {d:3}:");
        for n in [
            Switches::Finite(0),
            Switches::Finite(1),
            Switches::Finite(2),
            Switches::Finite(5),
            Switches::Infinite,
        ] {
            match table4(d, n) {
                Some(v) => print!("  {v:.6}"),
                None => print!("  {:>8}", "-"),
            }
            if let (Switches::Finite(k), true) = (n, d > 0.0 && d < 1.0) {
                print!(" [{:.6}]", table4_printed_underdamped(d, k));
            }
        }
        println!();
    }
    let ds = [0.0, 0.4, 1.0, 2.0];
    print!("eq. 40 (velocity source)");
    for d in ds {
        print!("  {:.6}", speed_gain(10.0, d, 1.0));
    }
    println!();
    for n in [250, 500, 1000, 2000, 4000] {
        for source in Source::ALL {
            print!("N={n:5} {source:?}");
            for d in ds {
                let t0 = std::time::Instant::now();
                let s = solve(&Problem::table5(source, d, n))?;
                print!(
                    "  {:.6} ({} it, {:.2} s)",
                    s.speed_gain(1.0),
                    s.iterations,
                    t0.elapsed().as_secs_f64()
                );
            }
            println!();
        }
    }
    Ok(())
}
