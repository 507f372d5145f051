//! The hot calls allocate nothing once the caches are filled: a Co-Simulation step of every
//! model (inputs moving between steps where a model has them, a whole throw for the Thrower,
//! events included) and a Model Exchange integrator step (time, states, derivatives,
//! indicators, completed step). A counting allocator in this test binary sees every allocation
//! of the instances, which run in-process.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use fmu::Model;
use fmu::instance::{Api, Instance, Interface};
use fmu::log::{MemorySink, Status};
use fmu::testing::vr;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    /// Allocations made by this thread (each test runs on its own thread).
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: every call is forwarded to the system allocator unchanged; the counter is a
// thread-local `Cell` with a const initializer, which does not allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's contract is the one `System.alloc` requires.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` or `realloc` above, that is from `System`.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: as for `dealloc`; the caller's contract is the one `System.realloc` requires.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// The motor source set before initialization (an enumeration; `None` for the models without
/// one), other Real values set then, and an input set to `amplitude sin(k / 10)` before step
/// `k`.
struct Drive<'a> {
    source: Option<i32>,
    start: &'a [(&'a str, f64)],
    moving: Option<(&'a str, f64)>,
}

impl Drive<'_> {
    const STILL: Drive<'static> = Drive {
        source: None,
        start: &[],
        moving: None,
    };

    fn moving(name: &str, amplitude: f64) -> Drive<'_> {
        Drive {
            moving: Some((name, amplitude)),
            ..Drive::STILL
        }
    }

    /// Sets the moving input for step `k` (its value reference resolved before the counted
    /// calls, since [`vr`] builds the variable list).
    fn before_step<M: Model>(i: &mut Instance<M>, input: Option<(u32, f64)>, k: usize) {
        if let Some((vr, amplitude)) = input {
            let v = amplitude * (k as f64 / 10.0).sin();
            assert_eq!(i.set(&[vr], &[v]), Status::Ok);
        }
    }

    fn input<M: Model>(&self) -> Option<(u32, f64)> {
        self.moving.map(|(name, a)| (vr::<M>(name), a))
    }
}

fn set<M: Model>(i: &mut Instance<M>, values: &[(&str, f64)]) {
    for (name, v) in values {
        assert_eq!(i.set(&[vr::<M>(name)], &[*v]), Status::Ok, "{name} = {v}");
    }
}

fn initialized<M: Model>(interface: Interface, drive: &Drive) -> Instance<M> {
    let sink = Box::new(MemorySink::default());
    let mut i = Instance::<M>::create("alloc", interface, Api::Fmi2, false, sink).unwrap();
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    if let Some(source) = drive.source {
        assert_eq!(i.set(&[vr::<M>("source")], &[source]), Status::Ok);
    }
    set(&mut i, drive.start);
    assert!(matches!(
        i.exit_initialization_mode(),
        Status::Ok | Status::Warning
    ));
    i
}

/// Allocations over `steps` Co-Simulation steps of `h`, after `warm_up` steps that may fill
/// caches.
fn cs_allocations<M: Model>(drive: &Drive, h: f64, warm_up: usize, steps: usize) -> u64 {
    let mut i = initialized::<M>(Interface::CoSimulation, drive);
    let input = drive.input::<M>();
    counted(warm_up, steps, |k| {
        Drive::before_step(&mut i, input, k);
        let t = k as f64 * h;
        assert_eq!(i.do_step(t, h), Status::Ok, "{} at t = {t}", M::INFO.name);
    })
}

/// Allocations made by `step(k)` for `k` in `warm_up..warm_up + steps`, after the first
/// `warm_up` calls (which may fill caches).
fn counted(warm_up: usize, steps: usize, mut step: impl FnMut(usize)) -> u64 {
    (0..warm_up).for_each(&mut step);
    let before = allocations();
    (warm_up..warm_up + steps).for_each(step);
    allocations() - before
}

/// Allocations over the second of two whole throws (0.5 s in steps of 1 ms), the instance reset
/// and initialized again between them.
fn second_throw_allocations(drive: &Drive) -> u64 {
    let mut i = initialized::<thrower::Thrower>(Interface::CoSimulation, drive);
    let throw = |i: &mut Instance<thrower::Thrower>| {
        for k in 0..500 {
            assert_eq!(i.do_step(k as f64 * 1e-3, 1e-3), Status::Ok);
        }
    };
    throw(&mut i);
    // The reset and the initialization may allocate (a fresh model value); the steps may not.
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    set(&mut i, drive.start);
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let before = allocations();
    throw(&mut i);
    allocations() - before
}

/// Allocations over `steps` explicit Euler steps of `h` of a Model Exchange host, after
/// `warm_up` steps.
fn me_allocations<M: Model>(drive: &Drive, h: f64, warm_up: usize, steps: usize) -> u64 {
    let mut i = initialized::<M>(Interface::ModelExchange, drive);
    loop {
        let (status, info) = i.new_discrete_states();
        assert_eq!(status, Status::Ok);
        if !info.new_discrete_states_needed {
            break;
        }
    }
    assert_eq!(i.enter_continuous_time_mode(), Status::Ok);
    let (n, m) = (M::N_STATES, M::N_EVENT_INDICATORS);
    let (mut x, mut dx, mut z) = (vec![0.0; n], vec![0.0; n], vec![0.0; m]);
    assert_eq!(i.get_continuous_states(&mut x), Status::Ok);
    let input = drive.input::<M>();
    counted(warm_up, steps, |k| {
        Drive::before_step(&mut i, input, k);
        assert_eq!(i.get_derivatives(&mut dx), Status::Ok);
        for (x, dx) in x.iter_mut().zip(&dx) {
            *x += h * dx;
        }
        assert_eq!(i.set_time((k + 1) as f64 * h), Status::Ok);
        assert_eq!(i.set_continuous_states(&x), Status::Ok);
        assert_eq!(i.get_event_indicators(&mut z), Status::Ok);
        assert_eq!(i.completed_integrator_step().0, Status::Ok);
    })
}

#[test]
fn co_simulation_steps_allocate_nothing() {
    use modal_arm::ModalArm;
    use modal_controller::ModalLimitCycleController;
    use optimal_excitation::OptimalExcitation;
    use viscoelastic_joint::ViscoElasticJoint;
    use vsa_arm::VsaArm;
    let steps = 200;
    for source in viscoelastic::Source::ALL {
        let drive = Drive {
            source: Some(source.value()),
            start: &[("D_J", 0.4)],
            ..Drive::moving("u", 1.0)
        };
        let n = cs_allocations::<ViscoElasticJoint>(&drive, 1e-3, 20, steps);
        assert_eq!(n, 0, "ViscoElasticJoint, source {}", source.value());
    }
    // A whole throw with its phase changes, events and release, after a first one has filled
    // the caches of its phases (kept over the reset, as a study's runs do).
    let n = second_throw_allocations(&Drive::STILL);
    assert_eq!(n, 0, "Thrower");
    let drive = Drive {
        start: &[("k", 1e5), ("B", 0.0)],
        ..Drive::STILL
    };
    assert_eq!(second_throw_allocations(&drive), 0, "Thrower, k = 1e5");
    let n = cs_allocations::<OptimalExcitation>(&Drive::STILL, 1e-3, 1, 499);
    assert_eq!(n, 0, "OptimalExcitation");
    let n = cs_allocations::<ModalArm>(&Drive::moving("uz1", 100.0), 1e-3, 20, steps);
    assert_eq!(n, 0, "ModalArm");
    let n = cs_allocations::<VsaArm>(&Drive::moving("tau_m1", 3.0), 1e-3, 20, steps);
    assert_eq!(n, 0, "VsaArm");
    let drive = Drive::moving("q1", 0.1);
    let n = cs_allocations::<ModalLimitCycleController>(&drive, 1e-3, 20, steps);
    assert_eq!(n, 0, "ModalLimitCycleController");
}

#[test]
fn model_exchange_integrator_steps_allocate_nothing() {
    use modal_arm::ModalArm;
    use thrower::Thrower;
    use viscoelastic_joint::ViscoElasticJoint;
    use vsa_arm::VsaArm;
    let steps = 200;
    let drive = Drive {
        source: Some(viscoelastic::Source::ALL[2].value()),
        ..Drive::moving("u", 1.0)
    };
    let n = me_allocations::<ViscoElasticJoint>(&drive, 1e-4, 5, steps);
    assert_eq!(n, 0, "ViscoElasticJoint");
    let n = me_allocations::<Thrower>(&Drive::STILL, 1e-5, 5, steps);
    assert_eq!(n, 0, "Thrower");
    let n = me_allocations::<ModalArm>(&Drive::moving("uz1", 100.0), 1e-4, 5, steps);
    assert_eq!(n, 0, "ModalArm");
    let n = me_allocations::<VsaArm>(&Drive::moving("tau_m1", 3.0), 1e-5, 5, steps);
    assert_eq!(n, 0, "VsaArm");
}

#[test]
fn the_counter_sees_an_allocation() {
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 16]);
    assert_eq!(allocations() - before, 1);
    drop(v);
}
