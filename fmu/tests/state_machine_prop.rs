//! Random call sequences never panic and always return a status the FMI 2.0 Co-Simulation state
//! machine allows; the lifecycle follows the standard's transitions.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmu::Model;
use fmu::instance::{Core, Instance, Lifecycle};
use fmu::log::{MemorySink, Status};
use oscillator::Oscillator;
use proptest::prelude::*;

#[derive(Debug, Clone)]
enum Op {
    Setup(bool),
    Enter,
    Exit,
    Step { h: usize, off_time: bool },
    Terminate,
    Reset,
    SetK(usize),
    SetF(usize),
    GetX(bool),
    GetState,
    SetState(usize),
}

const VALUES: [f64; 7] = [0.0, 1.0, -3.5, 16.0, f64::NAN, f64::INFINITY, 0.5];
const STEPS: [f64; 4] = [0.01, 0.1, 0.0, -0.1];

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        any::<bool>().prop_map(Op::Setup),
        Just(Op::Enter),
        Just(Op::Exit),
        (0..STEPS.len(), prop::bool::weighted(0.2))
            .prop_map(|(h, off_time)| Op::Step { h, off_time }),
        Just(Op::Terminate),
        Just(Op::Reset),
        (0..VALUES.len()).prop_map(Op::SetK),
        (0..VALUES.len()).prop_map(Op::SetF),
        any::<bool>().prop_map(Op::GetX),
        Just(Op::GetState),
        (0..8usize).prop_map(Op::SetState),
    ]
}

fn vr(name: &str) -> u32 {
    Oscillator::variables()
        .iter()
        .position(|v| v.name == name)
        .unwrap() as u32
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn random_calls_follow_the_state_machine(ops in prop::collection::vec(op(), 1..60)) {
        use Lifecycle as L;
        let mut i = Instance::<Oscillator>::new("p", false, Box::new(MemorySink::default())).unwrap();
        let mut saved: Vec<Core<Oscillator>> = Vec::new();
        for op in ops {
            let before = i.lifecycle();
            let (status, allowed): (Status, &[L]) = match op {
                Op::Setup(tol) => (i.setup_experiment(tol.then_some(1e-8), 0.0, None), &[L::Instantiated]),
                Op::Enter => (i.enter_initialization_mode(), &[L::Instantiated]),
                Op::Exit => (i.exit_initialization_mode(), &[L::InitializationMode]),
                Op::Step { h, off_time } => {
                    let t = i.time() + if off_time { 1.0 } else { 0.0 };
                    (i.do_step(t, STEPS[h]), &[L::StepComplete])
                }
                Op::Terminate => (i.terminate(), &[L::StepComplete]),
                Op::Reset => (i.reset(), &[L::Instantiated, L::InitializationMode, L::StepComplete, L::Terminated, L::Error]),
                Op::SetK(v) => (i.set(&[vr("k")], &[VALUES[v]]), &[L::Instantiated, L::InitializationMode]),
                Op::SetF(v) => (i.set(&[vr("F")], &[VALUES[v]]), &[L::Instantiated, L::InitializationMode, L::StepComplete]),
                Op::GetX(known) => {
                    let mut out = [0.0];
                    let r = if known { vr("x") } else { 999 };
                    (i.get(&[r], &mut out), &[L::InitializationMode, L::StepComplete, L::Terminated, L::Error])
                }
                Op::GetState => match i.get_state() {
                    Ok(core) => { saved.push(core); (Status::Ok, &[L::Instantiated, L::InitializationMode, L::StepComplete, L::Terminated, L::Error]) }
                    Err(s) => (s, &[L::Instantiated, L::InitializationMode, L::StepComplete, L::Terminated, L::Error]),
                },
                Op::SetState(k) => {
                    if saved.is_empty() { continue; }
                    let core = saved[k % saved.len()].clone();
                    let s = i.set_state(&core);
                    prop_assert_eq!(s, Status::Ok);
                    prop_assert_eq!(i.lifecycle(), core.lifecycle);
                    continue;
                }
            };
            prop_assert!(matches!(status, Status::Ok | Status::Error), "{:?} gave {:?}", op, status);
            let after = i.lifecycle();
            if !allowed.contains(&before) {
                prop_assert_eq!(status, Status::Error, "{:?} in {:?}", op, before);
                prop_assert_eq!(after, before, "a refused call changes nothing");
                continue;
            }
            match (&op, status) {
                (Op::Enter, Status::Ok) => prop_assert_eq!(after, L::InitializationMode),
                (Op::Exit, Status::Ok) => prop_assert_eq!(after, L::StepComplete),
                (Op::Exit, _) => prop_assert_eq!(after, L::Error),
                (Op::Terminate, Status::Ok) => prop_assert_eq!(after, L::Terminated),
                (Op::Reset, Status::Ok) => prop_assert_eq!(after, L::Instantiated),
                (Op::Reset, _) => prop_assert!(false, "reset refused in {:?}", before),
                (Op::Step { .. }, Status::Error) => prop_assert!(after == before || after == L::Error),
                _ => prop_assert_eq!(after, before),
            }
        }
    }
}
