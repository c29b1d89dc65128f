//! An evaluation of the equations of motion allocates nothing: counted by
//! a global allocator wrapper in this test binary.

// A global allocator is an unsafe trait; this test binary is the only
// place in the workspace that needs unsafe code.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use vehsim::integrate::Rk4;
use vehsim::model::Formulation;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Steps a formulation over the bump and counts allocations in the steps.
fn allocations_in_steps<F: Formulation>(mut f: F) -> usize {
    let model = vehsim::paper_vehicle();
    let (eq, v) = vehsim::initial_state(&model).unwrap();
    let mut x = vec![0.0; f.dimension()];
    f.initial_state(&eq.q, &v, &mut x).unwrap();
    let mut rk4 = Rk4::new(x.len());
    rk4.step(&mut f, 0.0, &mut x, 1e-3).unwrap(); // warm up
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for k in 1..1500 {
        rk4.step(&mut f, k as f64 * 1e-3, &mut x, 1e-3).unwrap();
    }
    ALLOCATIONS.load(Ordering::Relaxed) - before
}

#[test]
fn velocity_transform_evaluations_allocate_nothing() {
    let model = Arc::new(vehsim::paper_vehicle());
    let n = allocations_in_steps(vehsim::velocity_transform::VelocityTransform::new(model));
    assert_eq!(n, 0, "{n} allocations in 1499 RK4 steps");
}
