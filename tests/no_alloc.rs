//! Stepping allocates nothing: after `Engine::new`, `step1`/`step2` (Euler, with joint limits active and implicit
//! damping), RK4 and implicitfast steps, servo actuators with force ranges and gravity compensation, Jacobians and
//! J̇q̇ make no heap allocation, on hinge joints and on free and ball joints, with tendons and equality
//! constraints (counted by a global allocator, per thread: the test harness's own threads may allocate meanwhile,
//! and the engine runs on the calling thread only).

use impedance_lab::dynamics::{self, Engine};
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::model::Integrator;
use impedance_lab::sim::Simulator;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;

struct Counting;

thread_local! {
    /// This thread's allocations (const-initialised: reading it allocates nothing).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    // (during thread teardown the slot may be gone: such an allocation is not the engine's)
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
fn steps_do_not_allocate() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/baxter/baxter.xml");
    let mut model = load_file(&path, &LoadOptions::default()).expect("Baxter loads").model;
    // damping on the arms so the implicit-damping branch of Euler runs too
    for j in model.joints.iter_mut() {
        j.damping = 0.1;
    }
    // an edited model is finished again (its tree constants hold the joint damping)
    model.finish();
    for integrator in [Integrator::Euler, Integrator::Rk4, Integrator::ImplicitFast] {
        model.opt.integrator = integrator;
        let mut engine = Engine::new(model.clone());
        // push every arm joint hard so several limits are active
        let ctrl = vec![5.0; model.nu()];
        let site = model.site_id("right_ee").expect("site");
        let (mut jacp, mut jacr) = (vec![0.0; 3 * model.nv], vec![0.0; 3 * model.nv]);
        let mut rows = 0;
        let n = allocations_during(|| {
            for _ in 0..2000 {
                engine.step1();
                engine.site_jacobian(site, &mut jacp, &mut jacr);
                let _ = dynamics::site_jacdot_qdot(&engine.model, &engine.data, site);
                engine.set_ctrl(&ctrl);
                engine.step2();
                rows = rows.max(engine.data.efc.n);
            }
        });
        assert!(
            rows >= 3,
            "{integrator:?}: the run should press several limits, saw {rows} rows"
        );
        assert_eq!(n, 0, "{integrator:?}: {n} heap allocations in 2000 steps");
    }
}

#[test]
fn quaternion_joints_step_without_allocating() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/free_ball.xml");
    let mut model = load_file(&path, &LoadOptions::default())
        .expect("free_ball loads")
        .model;
    for integrator in [Integrator::Euler, Integrator::Rk4] {
        model.opt.integrator = integrator;
        let mut engine = Engine::new(model.clone());
        let qvel = vec![1.0; model.nv];
        let qpos = engine.qpos().to_vec();
        engine.set_state(0.0, &qpos, &qvel);
        let n = allocations_during(|| {
            for _ in 0..2000 {
                engine.step();
            }
        });
        assert_eq!(n, 0, "{integrator:?}: {n} heap allocations in 2000 steps");
        assert!(engine.qpos()[2] < 0.0, "{integrator:?}: the box fell");
    }
}

/// The same with tendons (springs, limits) and every equality kind (connect, weld, joint, tendon; body and site
/// forms): the constraint rows, their Jacobians and J̇q̇ terms reuse the buffers sized at load.
#[test]
fn steps_with_tendons_and_equalities_do_not_allocate() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/constraints");
    for file in ["tendon_pair.xml", "joint_equality.xml", "fourbar.xml", "weld.xml"] {
        let model = load_file(&dir.join(file), &LoadOptions::default())
            .expect("loads")
            .model;
        for integrator in [Integrator::Euler, Integrator::Rk4] {
            let mut model = model.clone();
            model.opt.integrator = integrator;
            let mut engine = Engine::new(model);
            let nv = engine.model.nv;
            let mut rows = 0;
            let n = allocations_during(|| {
                for k in 0..1000 {
                    for i in 0..nv {
                        engine.data.qfrc_applied[i] = if (k / 100 + i) % 2 == 0 { 3.0 } else { -3.0 };
                    }
                    engine.step1();
                    engine.step2();
                    rows = rows.max(engine.data.efc.n);
                }
            });
            assert!(rows >= 1, "{file} {integrator:?}: no constraint rows");
            assert_eq!(n, 0, "{file} {integrator:?}: {n} heap allocations in 1000 steps");
        }
    }
}

/// The actuator test arm (position, velocity, general affine servos, force ranges, gravcomp, actuatorgravcomp) with
/// each integrator.
#[test]
fn servo_steps_do_not_allocate() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/actuators_arm.xml");
    let mut model = load_file(&path, &LoadOptions::default()).expect("arm loads").model;
    assert!(model.bodies.iter().any(|b| b.gravcomp != 0.0));
    for integrator in [Integrator::Euler, Integrator::Rk4, Integrator::ImplicitFast] {
        model.opt.integrator = integrator;
        let mut engine = Engine::new(model.clone());
        let ctrl: Vec<f64> = (0..model.nu()).map(|a| 0.7 * (a as f64 + 1.0).sin()).collect();
        let n = allocations_during(|| {
            for _ in 0..2000 {
                engine.step1();
                engine.set_ctrl(&ctrl);
                engine.step2();
            }
        });
        assert!(engine.data.actuator_force.iter().any(|f| *f != 0.0));
        assert_eq!(n, 0, "{integrator:?}: {n} heap allocations in 2000 steps");
    }
}

/// Fluid drag (density, viscosity, wind; tests/data/fluid/fluid.xml) with each integrator, implicitfast's fluid
/// derivative included: the forces and the derivative's Jacobian columns are computed in place.
#[test]
fn fluid_steps_do_not_allocate() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fluid/fluid.xml");
    let model = load_file(&path, &LoadOptions::default()).expect("loads").model;
    for integrator in [Integrator::Euler, Integrator::Rk4, Integrator::ImplicitFast] {
        let mut model = model.clone();
        model.opt.integrator = integrator;
        let mut engine = Engine::new(model);
        let qvel = vec![1.0; engine.model.nv];
        let qpos = engine.qpos().to_vec();
        engine.set_state(0.0, &qpos, &qvel);
        let n = allocations_during(|| {
            for _ in 0..1000 {
                engine.step();
            }
        });
        assert_eq!(n, 0, "{integrator:?}: {n} heap allocations in 1000 steps");
        assert!(
            engine.passive().iter().any(|f| f.abs() > 1e-3),
            "{integrator:?}: no fluid force"
        );
    }
}

/// Sensors (touch, force, torque, frame, joint and actuator sensors, one not computed) with contacts, each
/// integrator: every stage writes `sensordata` and the post-constraint pass (`cfrc_ext`, `cfrc_int`) in place.
#[test]
fn sensor_steps_do_not_allocate() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sensors/sensors.xml");
    let model = load_file(&path, &LoadOptions::default()).expect("loads").model;
    for integrator in [Integrator::Euler, Integrator::Rk4, Integrator::ImplicitFast] {
        let mut model = model.clone();
        model.opt.integrator = integrator;
        let mut engine = Engine::new(model);
        engine.set_ctrl(&[0.5, -0.3]);
        let n = allocations_during(|| {
            for _ in 0..500 {
                engine.step();
            }
        });
        assert_eq!(n, 0, "{integrator:?}: {n} heap allocations in 500 steps");
        assert!(
            !engine.data.collisions.contacts().is_empty(),
            "{integrator:?}: the bodies rest on the floor"
        );
        let touch = engine.model.sensor_id("ball_touch").expect("sensor");
        assert!(
            engine.data.sensordata[engine.model.sensors[touch].adr] > 0.0,
            "{integrator:?}: the resting ball touches"
        );
    }
}
