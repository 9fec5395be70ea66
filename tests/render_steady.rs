//! Rendering a steady sequence does not grow memory: after a 60-frame warm-up, each further window of 60 frames of
//! a moving simulation with overlays (same size, frames read back) leaves the live heap within a small bound.

mod support;

use impedance_lab::dynamics::forward_kinematics;
use impedance_lab::render::{OrbitCamera, OverlayState};
use impedance_lab::simulation::Simulation;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicIsize, Ordering};

struct Counting;
static LIVE_BYTES: AtomicIsize = AtomicIsize::new(0);

// SAFETY: forwards to the system allocator unchanged; only tracks the live byte count.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE_BYTES.fetch_add(layout.size() as isize, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE_BYTES.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LIVE_BYTES.fetch_add(new_size as isize - layout.size() as isize, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn a_steady_sequence_keeps_the_live_heap_flat() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    let mut sim = Simulation::preset("fig3").unwrap();
    let mut view = OverlayState::new(&sim);
    let mut scene = gpu.scene(&sim.engine.model, None).unwrap();
    let camera = OrbitCamera::default();
    let size = (320, 180);
    let mut rgba = Vec::new();
    let mut frame = |sim: &mut Simulation, view: &mut OverlayState| {
        for _ in 0..33 {
            sim.step();
            view.observe(sim);
        }
        forward_kinematics(&sim.engine.model, &mut sim.engine.data);
        let overlays = view.build(sim, &camera, size.1 as f32);
        scene.set_overlays(&gpu.device, &gpu.queue, overlays);
        gpu.render_into(
            &mut scene,
            &sim.engine.model,
            &sim.engine.data,
            &camera,
            size,
            Some(&mut rgba),
        )
        .unwrap();
    };
    // Warm-up: the trail fills (240 points at ≥ 2 mm spacing), caches and pools settle.
    for _ in 0..60 {
        frame(&mut sim, &mut view);
    }
    let mut growth = 0;
    for window in 0..3 {
        let before = LIVE_BYTES.load(Ordering::Relaxed);
        for _ in 0..60 {
            frame(&mut sim, &mut view);
        }
        growth = growth.max(LIVE_BYTES.load(Ordering::Relaxed) - before);
        eprintln!(
            "live heap growth over frames {}..{}: {growth} bytes",
            60 * (window + 1),
            60 * (window + 2)
        );
    }
    // One 320×180 frame is 230 kB; a per-frame leak of even 1 kB would show as 60 kB. 32 kB leaves room for
    // driver-side lazily created state (measured on llvmpipe/lavapipe: 0 bytes per window).
    assert!(
        growth < 32 * 1024,
        "live heap grew by up to {growth} bytes in a window of 60 frames"
    );
}
