//! Our sensors, external body wrenches and contact forces agree with MuJoCo 4.0.1 at ≥ 200 seeded random states
//! of an authored scene (tests/data/sensors/sensors.xml), most of them in contact: the same `sensor_adr` and
//! `sensor_dim` for every sensor, every computed sensor's `sensordata` (cutoff included, noise not added),
//! `cfrc_ext` of every body and `mj_contactForce` of every contact ≤ 1e-10 relative (to the largest of MuJoCo's
//! values of the sensor / body / contact, absolute below 1), with MuJoCo's solver at tolerance 1e-15. With
//! elliptic cones both engines solve the contact forces iteratively (Newton), which agree to ~1e-10, and a free
//! body's `force` sensor (the interaction with the world through its free joint, physically zero) reads each
//! solver's residual of the equations of motion (MuJoCo's up to ~1e-7 N): there the force-derived values are
//! held to [`ELLIPTIC_TOL`], a free body's force and torque sensors to 100 × that; the few states where the two
//! solvers' constraint forces differ (> 1e-6 relative: a solver matter) are counted, bounded and skipped.
#![cfg(feature = "mujoco")]

use impedance_lab::dynamics::Engine;
use impedance_lab::dynamics::sensor::contact_force;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::model::{SensorData, SensorKind};
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use std::path::Path;

/// Sensor values, body wrenches and contact forces, relative to the largest of MuJoCo's values (absolute
/// below 1).
const REL_TOL: f64 = 1e-10;
/// Force-derived values with elliptic cones (see the module doc).
const ELLIPTIC_TOL: f64 = 1e-7;
/// Seeded random states.
const STATES: usize = 240;

fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |a, &v| a.max(v.abs()))
}

/// max |ours − theirs| / max(1, max |theirs|).
fn rel_err(ours: &[f64], theirs: &[f64]) -> f64 {
    assert_eq!(ours.len(), theirs.len(), "lengths differ");
    let diff = ours.iter().zip(theirs).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    diff / max_abs(theirs).max(1.0)
}

/// A uniformly random unit quaternion (w, x, y, z).
fn unit_quaternion(rng: &mut fastrand::Rng) -> [f64; 4] {
    loop {
        let q: [f64; 4] = std::array::from_fn(|_| rng.f64() * 2.0 - 1.0);
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n > 0.1 && n <= 1.0 {
            return q.map(|x| x / n);
        }
    }
}

/// A state with the free bodies near the floor (centres at heights −0.02 … 0.15, around their authored x, y),
/// random orientations, the arm's joints anywhere in their ranges, velocities within ±1 and controls within ±2
/// (beyond the shoulder motor's control range).
fn random_state(sim: &MujocoSim, rng: &mut fastrand::Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut qpos = vec![0.0; sim.nq()];
    for (i, j) in sim.joints().iter().enumerate() {
        let a = j.qpos_adr;
        match j.kind {
            0 => {
                let centre = [[0.3, 0.3], [0.0, 0.0]][i.min(1)];
                qpos[a] = centre[0] + 0.2 * (rng.f64() - 0.5);
                qpos[a + 1] = centre[1] + 0.2 * (rng.f64() - 0.5);
                qpos[a + 2] = -0.02 + 0.17 * rng.f64();
                qpos[a + 3..a + 7].copy_from_slice(&unit_quaternion(rng));
            }
            _ => {
                let (l, h) = j.range.unwrap_or((-1.0, 1.0));
                qpos[a] = l + (h - l) * rng.f64();
            }
        }
    }
    let qvel = (0..sim.nv()).map(|_| rng.f64() * 2.0 - 1.0).collect();
    let ctrl = (0..sim.nu()).map(|_| rng.f64() * 4.0 - 2.0).collect();
    (qpos, qvel, ctrl)
}

#[derive(Default)]
struct Totals {
    states_in_contact: usize,
    contacts: usize,
    touches: usize,
    clamped: usize,
    max_sensor_err: f64,
    max_cfrc_err: f64,
    max_contact_err: f64,
    solver_mismatch: usize,
}

fn scene() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sensors/sensors.xml")
}

#[test]
fn sensors_cfrc_ext_and_contact_forces_agree_with_mujoco() {
    crosscheck(&scene(), 31, REL_TOL);
}

/// The same scene with elliptic friction cones (MuJoCo's primal solver): the contact force is the contact's rows.
#[test]
fn with_elliptic_cones_sensors_and_contact_forces_agree_with_mujoco() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = std::fs::read_to_string(scene()).expect("scene");
    let elliptic = text.replace(
        r#"<option gravity="0 0 -9.81" magnetic="0.1 -0.4 0.2"/>"#,
        r#"<option gravity="0 0 -9.81" magnetic="0.1 -0.4 0.2" cone="elliptic" impratio="3"/>"#,
    );
    assert_ne!(text, elliptic, "the option line was found");
    let path = dir.path().join("sensors_elliptic.xml");
    std::fs::write(&path, elliptic).expect("write the scene");
    crosscheck(&path, 32, ELLIPTIC_TOL);
}

/// Load `path` in both engines and compare them at [`STATES`] random states.
fn crosscheck(path: &Path, seed: u64, force_tol: f64) {
    let path = path.to_path_buf();
    let loaded = load_file(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("our loader: {e}"));
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.message.contains("distance") && w.message.contains("NaN")),
        "the geom distance is reported as not computed: {:?}",
        loaded.warnings
    );
    let mut ours = Engine::new(loaded.model);
    let mut theirs = MujocoSim::load(&path, None).expect("MuJoCo loads the scene");
    theirs.set_solver_tolerance(1e-15, 1000);

    // the layout: every sensor at MuJoCo's address with MuJoCo's dimension
    let sensors = ours.model.sensors.clone();
    let model = ours.model.clone();
    let on_free_body = |site: usize| {
        let body = model.sites[site].body;
        model
            .joints
            .iter()
            .any(|j| j.body == body && j.kind == impedance_lab::model::JointKind::Free)
    };
    assert_eq!(sensors.len(), theirs.nsensor(), "nsensor");
    assert_eq!(ours.model.nsensordata, theirs.nsensordata(), "nsensordata");
    for (i, s) in sensors.iter().enumerate() {
        assert_eq!(s.adr, theirs.sensor_adr()[i] as usize, "sensor {} adr", s.name);
        assert_eq!(s.dim, theirs.sensor_dim()[i] as usize, "sensor {} dim", s.name);
    }

    let mut rng = fastrand::Rng::with_seed(seed);
    let mut t = Totals::default();
    for state in 0..STATES {
        let label = format!("state {state}");
        let (qpos, qvel, ctrl) = random_state(&theirs, &mut rng);
        theirs.set_ctrl(&ctrl);
        theirs.set_state(0.0, &qpos, &qvel);
        theirs.forward();
        ours.set_ctrl(&ctrl);
        ours.set_state(0.0, &qpos, &qvel);

        let names = |g: [usize; 2]| (theirs.geom_name(g[0]), theirs.geom_name(g[1]));
        let mine = ours.data.collisions.contacts();
        let reference = theirs.contacts();
        assert_eq!(
            mine.iter().map(|c| names(c.geom)).collect::<Vec<_>>(),
            reference.iter().map(|c| names(c.geom)).collect::<Vec<_>>(),
            "{label}: contacts"
        );
        if !mine.is_empty() {
            t.states_in_contact += 1;
        }
        t.contacts += mine.len();
        // with elliptic cones, a state where the two Newton solvers reach different forces compares no forces
        // (a solver matter, tests/crosscheck_contacts.rs's; counted and bounded below)
        if force_tol > REL_TOL && rel_err(&ours.data.efc.force[..ours.data.efc.n], theirs.efc_force()) > 1e-6 {
            t.solver_mismatch += 1;
            continue;
        }
        for i in 0..mine.len() {
            let (a, b) = (contact_force(&ours.data, i), theirs.contact_force(i));
            let e = rel_err(&a, &b);
            assert!(
                e <= force_tol,
                "{label}: contact {i} force differs by {e:e}: ours {a:?}, MuJoCo {b:?}"
            );
            t.max_contact_err = t.max_contact_err.max(e);
        }

        let data = theirs.sensordata().to_vec();
        for s in &sensors {
            let r = s.range();
            if let SensorKind::Unsupported { .. } = s.kind {
                assert!(
                    ours.data.sensordata[r].iter().all(|x| x.is_nan()),
                    "{label}: {} is NaN",
                    s.name
                );
                continue;
            }
            let (a, b) = (&ours.data.sensordata[r.clone()], &data[r]);
            let e = rel_err(a, b);
            let tol = match s.kind {
                // the interaction of a free body with the world: each solver's residual (see the module doc)
                SensorKind::Force { site } | SensorKind::Torque { site } if on_free_body(site) => {
                    force_tol.max(REL_TOL) * if force_tol > REL_TOL { 100.0 } else { 1.0 }
                }
                _ if s.kind.stage() == impedance_lab::model::SensorStage::Acceleration => force_tol,
                _ => REL_TOL,
            };
            assert!(
                e <= tol,
                "{label}: sensor {} ({}) differs by {e:e}: ours {a:?}, MuJoCo {b:?}",
                s.name,
                s.kind.tag()
            );
            t.max_sensor_err = t.max_sensor_err.max(e);
            if matches!(s.kind, SensorKind::Touch { .. }) && b[0] > 0.0 {
                t.touches += 1;
            }
            if s.cutoff > 0.0 && s.datatype() != SensorData::Quaternion && b.iter().any(|x| x.abs() == s.cutoff) {
                t.clamped += 1;
            }
        }

        let nb = ours.model.bodies.len();
        let cfrc: Vec<f64> = ours.data.cfrc_ext.iter().flatten().copied().collect();
        let reference = theirs.cfrc_ext();
        assert_eq!(reference.len(), 6 * nb, "cfrc_ext length");
        for b in 0..nb {
            let e = rel_err(&cfrc[6 * b..6 * b + 6], &reference[6 * b..6 * b + 6]);
            assert!(
                e <= force_tol,
                "{label}: cfrc_ext of body {b} differs by {e:e}: ours {:?}, MuJoCo {:?}",
                &cfrc[6 * b..6 * b + 6],
                &reference[6 * b..6 * b + 6]
            );
            t.max_cfrc_err = t.max_cfrc_err.max(e);
        }
    }
    eprintln!(
        "{}: {} of {STATES} states in contact, {} contacts, {} touch readings > 0, {} clamped readings; \
         sensordata ≤ {:e}, cfrc_ext ≤ {:e}, contact forces ≤ {:e}; {} states skipped (solvers' forces differ)",
        path.display(),
        t.states_in_contact,
        t.contacts,
        t.touches,
        t.clamped,
        t.max_sensor_err,
        t.max_cfrc_err,
        t.max_contact_err,
        t.solver_mismatch
    );
    assert!(
        t.solver_mismatch <= STATES / 20,
        "{} states where the solvers' forces differ",
        t.solver_mismatch
    );
    assert!(
        t.states_in_contact >= STATES / 2,
        "only {} states in contact",
        t.states_in_contact
    );
    assert!(t.touches >= STATES / 4, "only {} touch readings", t.touches);
    assert!(t.clamped >= 20, "only {} clamped readings", t.clamped);
}

/// Stepping from the authored pose (the box and ball dropping onto the floor and resting, the arm swinging down
/// under its motors onto the floor and the ball) with Euler and with RK4: after every step both engines'
/// `sensordata` agree (≤ 1e-6 relative: MuJoCo's solver leaves residuals of ~1e-8 in q̈ that the 400 steps
/// integrate; a sensor computed one stage or one step off would differ by ~h q̈ ≈ 1e-3), so each stage's
/// sensors are computed where MuJoCo computes them (the acceleration sensors before the integration, none in
/// RK4's inner stages); the free box's force and torque sensors, which read MuJoCo's solver residual, to 1e-5.
#[test]
fn sensors_agree_while_stepping() {
    for rk4 in [false, true] {
        let loaded = load_file(&scene(), &LoadOptions::default()).expect("our loader");
        let mut model = loaded.model;
        if rk4 {
            model.opt.integrator = impedance_lab::model::Integrator::Rk4;
        }
        let mut ours = Engine::new(model);
        let mut theirs = MujocoSim::load(&scene(), None).expect("MuJoCo loads the scene");
        theirs.set_solver_tolerance(1e-15, 1000);
        if rk4 {
            theirs.use_rk4();
        }
        let ctrl = [0.7, -0.4];
        ours.set_ctrl(&ctrl);
        theirs.set_ctrl(&ctrl);
        let (mut worst, mut touching) = (0.0f64, 0usize);
        for step in 0..400 {
            ours.step();
            theirs.step();
            let (a, b) = (&ours.data.sensordata, theirs.sensordata());
            for s in &ours.model.sensors {
                if matches!(s.kind, SensorKind::Unsupported { .. }) {
                    continue;
                }
                let e = rel_err(&a[s.range()], &b[s.range()]);
                // a free body's interaction with the world is physically zero: it reads MuJoCo's residual of the
                // equations of motion (up to ~1e-8 N here), ours is ~1e-30
                let free = match s.kind {
                    SensorKind::Force { site } | SensorKind::Torque { site } => {
                        let body = ours.model.sites[site].body;
                        ours.model
                            .joints
                            .iter()
                            .any(|j| j.body == body && j.kind == impedance_lab::model::JointKind::Free)
                    }
                    _ => false,
                };
                assert!(
                    e <= if free { 1e-5 } else { 1e-6 },
                    "rk4 {rk4}, step {step}: sensor {} differs by {e:e}: ours {:?}, MuJoCo {:?}",
                    s.name,
                    &a[s.range()],
                    &b[s.range()]
                );
                if !free {
                    worst = worst.max(e);
                }
                if matches!(s.kind, SensorKind::Touch { .. }) && b[s.adr] > 0.0 {
                    touching += 1;
                }
            }
        }
        eprintln!("rk4 {rk4}: 400 steps, sensordata ≤ {worst:e}, {touching} touch readings > 0");
        assert!(touching >= 400, "only {touching} touch readings");
    }
}

/// Connect and weld constraints, by bodies and by sites, and a spatial tendon's total force (limit and
/// friction-loss rows, motor, spring-damper) along its path (tests/data/sensors/equality.xml, contacts off):
/// their forces enter `cfrc_ext` and the force and torque sensors of the bodies they pull, ≤ 1e-10 relative at
/// 200 random states, about half of them with the tendon at a limit.
#[test]
fn equality_forces_enter_cfrc_ext_and_the_force_sensors() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/sensors/equality.xml");
    let loaded = load_file(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("our loader: {e}"));
    let mut ours = Engine::new(loaded.model);
    let mut theirs = MujocoSim::load(&path, None).expect("MuJoCo loads the scene");
    theirs.set_solver_tolerance(1e-15, 1000);
    let mut rng = fastrand::Rng::with_seed(41);
    let (mut worst, mut largest, mut limits, mut joint_limits) = (0.0f64, 0.0f64, 0usize, 0usize);
    for state in 0..200 {
        let mut qpos = vec![0.0; theirs.nq()];
        for j in theirs.joints() {
            let a = j.qpos_adr;
            match j.kind {
                0 => {
                    qpos[a..a + 3].copy_from_slice(&[0.5 + 0.2 * rng.f64(), 0.2 * rng.f64(), 0.8 + 0.2 * rng.f64()]);
                    qpos[a + 3..a + 7].copy_from_slice(&unit_quaternion(&mut rng));
                }
                1 => qpos[a..a + 4].copy_from_slice(&unit_quaternion(&mut rng)),
                _ => {
                    // 10 % beyond each end of the range: the limits are often violated
                    let (l, h) = j.range.unwrap_or((-1.0, 1.0));
                    qpos[a] = l - 0.1 * (h - l) + 1.2 * (h - l) * rng.f64();
                }
            }
        }
        let qvel: Vec<f64> = (0..theirs.nv()).map(|_| rng.f64() * 2.0 - 1.0).collect();
        let ctrl = [rng.f64() * 4.0 - 2.0];
        theirs.set_ctrl(&ctrl);
        ours.set_ctrl(&ctrl);
        theirs.set_state(0.0, &qpos, &qvel);
        ours.set_state(0.0, &qpos, &qvel);
        let at_limit =
            |f: fn(&impedance_lab::dynamics::RowKind) -> bool| ours.data.efc.kind[..ours.data.efc.n].iter().any(f);
        limits += usize::from(at_limit(|k| {
            matches!(k, impedance_lab::dynamics::RowKind::TendonLimit(_))
        }));
        joint_limits += usize::from(at_limit(|k| {
            matches!(k, impedance_lab::dynamics::RowKind::JointLimit(_))
        }));
        let cfrc: Vec<f64> = ours.data.cfrc_ext.iter().flatten().copied().collect();
        let reference = theirs.cfrc_ext();
        for b in 0..ours.model.bodies.len() {
            let e = rel_err(&cfrc[6 * b..6 * b + 6], &reference[6 * b..6 * b + 6]);
            assert!(
                e <= REL_TOL,
                "state {state}: cfrc_ext of body {b} differs by {e:e}: ours {:?}, MuJoCo {:?}",
                &cfrc[6 * b..6 * b + 6],
                &reference[6 * b..6 * b + 6]
            );
            worst = worst.max(e);
        }
        largest = largest.max(max_abs(reference));
        let e = rel_err(&ours.data.sensordata, theirs.sensordata());
        assert!(
            e <= REL_TOL,
            "state {state}: sensordata differs by {e:e}: ours {:?}, MuJoCo {:?}",
            ours.data.sensordata,
            theirs.sensordata()
        );
        worst = worst.max(e);
    }
    eprintln!(
        "equality.xml: 200 states ({limits} with the tendon at a limit, {joint_limits} with a joint at one), \
         cfrc_ext and sensordata ≤ {worst:e} (largest wrench {largest:.1})"
    );
    assert!(joint_limits >= 40, "only {joint_limits} states with a joint at a limit");
    assert!(largest > 1.0, "the constraints pull ({largest})");
    assert!(limits >= 40, "only {limits} states with the tendon at a limit");
}

/// `<flag sensor="disable"/>`: neither engine computes sensors, `sensordata` stays zero.
#[test]
fn disabled_sensors_leave_sensordata_alone() {
    let dir = tempfile::tempdir().expect("temp dir");
    let text = std::fs::read_to_string(scene()).expect("scene");
    let off = text.replace(
        r#"<option gravity="0 0 -9.81" magnetic="0.1 -0.4 0.2"/>"#,
        r#"<option gravity="0 0 -9.81" magnetic="0.1 -0.4 0.2"><flag sensor="disable"/></option>"#,
    );
    let path = dir.path().join("sensors_off.xml");
    std::fs::write(&path, off).expect("write the scene");
    let loaded = load_file(&path, &LoadOptions::default()).expect("our loader");
    assert!(!loaded.model.opt.sensor_enabled);
    let mut ours = Engine::new(loaded.model);
    let mut theirs = MujocoSim::load(&path, None).expect("MuJoCo loads the scene");
    for _ in 0..10 {
        ours.step();
        theirs.step();
    }
    assert!(
        ours.data.sensordata.iter().all(|&x| x == 0.0),
        "{:?}",
        ours.data.sensordata
    );
    assert_eq!(ours.data.sensordata, theirs.sensordata());
}
