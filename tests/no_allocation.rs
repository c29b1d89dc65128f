//! An evaluation of the equations of motion allocates nothing: counted by
//! a global allocator wrapper in this test binary.

// A global allocator is an unsafe trait; this test binary is the only
// place in the workspace that needs unsafe code.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::Arc;

use vehsim::integrate::Rk4;
use vehsim::model::Formulation;

struct Counting;

thread_local! {
    /// Allocations made by this thread (tests run on threads of their own).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() -> usize {
    ALLOCATIONS.with(Cell::get)
}

fn bump() {
    // `try_with`: the allocator also runs while thread-locals are torn down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Steps a formulation over the bump and counts allocations in the steps.
fn allocations_in_steps<F: Formulation>(f: F) -> usize {
    allocations_in_steps_of(f, 1e-3)
}

/// Steps a formulation from its model's initial state at `dt` and counts
/// allocations in the steps.
fn allocations_in_steps_of<F: Formulation>(mut f: F, dt: f64) -> usize {
    let model = f.model().clone();
    let (eq, v) = vehsim::initial_state(&model).unwrap();
    let mut x = vec![0.0; f.dimension()];
    f.initial_state(&eq.q, &v, &mut x).unwrap();
    let mut rk4 = Rk4::new(x.len());
    rk4.step(&mut f, 0.0, &mut x, dt).unwrap(); // warm up
    let before = count();
    for k in 1..1500 {
        rk4.step(&mut f, k as f64 * dt, &mut x, dt).unwrap();
    }
    count() - before
}

/// Closed loops, planar (Andrews' mechanism) and spatial (Bricard's), every
/// method: the cut rows, the Schur complements, the projections and the
/// kinematic superelements' closure solves allocate nothing either.
#[test]
fn loop_evaluations_allocate_nothing() {
    // And a double wishbone: a spherical joint's massless links, a weld,
    // the Cartesian method's massless pivots; the whole HMMWV; the
    // MacPherson rig (its moving road; a kinematic superelement of two
    // coordinates, the sprung mass's and the lower arm's).
    for name in [
        "models/andrews.toml",
        "models/bricard.toml",
        "tests/data/double-wishbone-corner.toml",
        "models/hmmwv.toml",
        "models/macpherson-corner.toml",
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
        let model = Arc::new(vehsim::load_model(&path).unwrap());
        let options = vehsim::RunOptions::from_model(&model);
        let dt = options.step;
        let counts = [
            allocations_in_steps_of(vehsim::recursive::Recursive::new(Arc::clone(&model)), dt),
            allocations_in_steps_of(
                vehsim::velocity_transform::VelocityTransform::new(Arc::clone(&model)),
                dt,
            ),
            allocations_in_steps_of(
                vehsim::superelement::Superelement::new(Arc::clone(&model)).unwrap(),
                dt,
            ),
            allocations_in_steps_of(
                vehsim::cartesian::Cartesian::new(Arc::clone(&model), options.cartesian()).unwrap(),
                dt,
            ),
        ];
        assert_eq!(counts, [0; 4], "{name}: allocations in 1499 RK4 steps, by method");
    }
}

#[test]
fn recursive_evaluations_allocate_nothing() {
    let model = Arc::new(vehsim::paper_vehicle());
    let n = allocations_in_steps(vehsim::recursive::Recursive::new(model));
    assert_eq!(n, 0, "{n} allocations in 1499 RK4 steps");
}

#[test]
fn velocity_transform_evaluations_allocate_nothing() {
    let model = Arc::new(vehsim::paper_vehicle());
    let n = allocations_in_steps(vehsim::velocity_transform::VelocityTransform::new(model));
    assert_eq!(n, 0, "{n} allocations in 1499 RK4 steps");
}

/// The counter sees allocations (so a zero above means something).
#[test]
fn the_counter_counts() {
    let before = count();
    let v: Vec<f64> = std::hint::black_box(vec![1.0; 16]);
    assert!(count() > before);
    drop(v);
}

/// The full car of `shared/spec/full-vehicle.md`, every method (the
/// Cartesian one with its projection after each step).
#[test]
fn full_car_evaluations_allocate_nothing() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/full-car.toml");
    let model = Arc::new(vehsim::load_model(&path).unwrap());
    let options = vehsim::RunOptions::from_model(&model);
    let counts = [
        allocations_in_steps(vehsim::recursive::Recursive::new(Arc::clone(&model))),
        allocations_in_steps(vehsim::velocity_transform::VelocityTransform::new(Arc::clone(
            &model,
        ))),
        allocations_in_steps(vehsim::superelement::Superelement::new(Arc::clone(&model)).unwrap()),
        allocations_in_steps(
            vehsim::cartesian::Cartesian::new(Arc::clone(&model), options.cartesian()).unwrap(),
        ),
    ];
    assert_eq!(counts, [0; 4], "allocations in 1499 RK4 steps, by method");
}

/// A ride's memory is bounded whatever its length: after the buffers are
/// made, the rows (the run, the weighting filters, the running r.m.s.,
/// the tire loads and the travel) allocate nothing, so a run twice as long
/// allocates exactly as often.
#[test]
fn a_ride_allocates_the_same_however_long_it_runs() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("models/full-car-class-c.toml");
    let model = Arc::new(vehsim::load_model(&path).unwrap());
    let allocations = |end_time: f64| {
        let mut options = vehsim::RunOptions::from_model(&model);
        options.end_time = end_time;
        let before = count();
        let report = vehsim::ride::ride(
            &model,
            vehsim::Method::Recursive,
            &options,
            vehsim::ride::RideOptions::default(),
            &|_, _| {},
        )
        .unwrap();
        let n = count() - before;
        drop(report);
        n
    };
    // Both past the 10 s the time history keeps.
    let (short, long) = (allocations(12.0), allocations(24.0));
    assert_eq!(short, long, "a 12 s ride allocates {short} times, a 24 s one {long}");
}
