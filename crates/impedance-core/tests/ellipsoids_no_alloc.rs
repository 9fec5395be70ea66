//! Computing an arm's ellipsoids per frame allocates nothing (`ArmEllipsoids::compute` and
//! `ArmMatrices::ellipsoids`, joint + position + orientation terms, K_eff and B_eff positive definite; the joint
//! term in the null space, K_eff not symmetric), and
//! neither does a step with the probe's external wrench on (counted by a per-thread global allocator).

use impedance_core::analysis::ArmEllipsoids;
use impedance_core::simulation::{ExternalWrench, Simulation, WrenchProfile};
use nalgebra::Vector3;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

// SAFETY: forwards to the system allocator unchanged; only counts calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn per_frame_ellipsoids_and_the_wrench_do_not_allocate() {
    frames_do_not_allocate("fig6");
}

#[test]
fn per_frame_ellipsoids_with_the_joint_term_in_the_null_space_do_not_allocate() {
    // Nᵀ K_q column by column and the non-symmetric solve (general_compliance)
    frames_do_not_allocate("fig8_null_space");
}

fn frames_do_not_allocate(preset: &str) {
    let mut sim = Simulation::preset(preset).expect("a preset");
    sim.control();
    let mut e: Vec<ArmEllipsoids> = sim
        .arms
        .iter()
        .map(|a| ArmEllipsoids::new(&a.controller, &sim.engine.model))
        .collect();
    let site = sim.arms[0].controller.arm.site;
    sim.external_wrench = Some(ExternalWrench {
        site,
        force_world_n: Vector3::new(0.0, 0.0, 2.0),
        torque_world_n_m: Vector3::new(0.1, 0.0, 0.0),
        profile: WrenchProfile::Sine {
            start_s: 0.0,
            frequency_hz: 0.2,
        },
    });
    let mut semi_axes_sum = 0.0;
    let n = allocations_during(|| {
        for _ in 0..50 {
            sim.step();
            for (a, ell) in sim.arms.iter().zip(e.iter_mut()) {
                let m = ell.compute(&sim.engine.model, &sim.engine.data, &a.controller);
                for (_, r) in m.ellipsoids().iter() {
                    if let Ok(el) = r {
                        semi_axes_sum += el.semi_axes.iter().sum::<f64>();
                    }
                }
            }
        }
    });
    assert_eq!(n, 0, "{preset}: allocations per 50 frames");
    assert!(semi_axes_sum.is_finite() && semi_axes_sum > 0.0);
}
