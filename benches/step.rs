//! Simulation speed on the Baxter model: steps/s of our engine with zero torque and with a per-arm joint + task
//! impedance controller computed every step; with `--features mujoco`, MuJoCo's `mj_step1`/`mj_step2` on the same
//! XML with the same controller through the same [`Simulator`] interface; per-call cost of each algorithm. And
//! the Franka Panda with its hand (Menagerie `panda.xml`: 9 DoFs, the fingers' tendon and equality, eight
//! `general` servos holding the home posture, implicitfast), ours and MuJoCo's, both with contacts on (the panda
//! file has no floor: its self-contacts are excluded, so it makes none at home).
//!
//! `contact/*` (`support/contacts.rs`): scenes with contacts, ours and MuJoCo's in one run — resting primitives,
//! ten stacked boxes, the Panda pressing its hand on a table, the Robotiq 2F-85 closing on its hanging box.
//!
//! `step/*/moving` (ours and MuJoCo): both arms moving all run under the same joint + task impedance controller,
//! its targets following min-jerk segments between the start posture and an offset one (and their end-effector
//! points), 2 s each way; one iteration is the same 20,000 steps (20 s) from the same start, and the setup checks
//! once, before timing, that the two engines' trajectories agree to 1e-5 rad.
//!
//! `kernel/<robot>/*`: per-call cost of the dynamics kernels on the Panda (arm + hand, 9 DoFs), the iiwa 14
//! (7) and Baxter (19), the figures Pinocchio's benchmarks report. Method: 10⁵ random states drawn once (each
//! joint uniform in its range, or in [−π, π] when it has none; q̇ uniform in [−1, 1] rad/s; a fixed seed), and
//! every timed call first copies the next state's q (and q̇ for the bias forces) into the [`dynamics::Data`] and then runs
//! `kinematics` = [`dynamics::body_kinematics`] (body frames, joint axes, motion subspaces and spatial inertias:
//! more than Pinocchio's `forwardKinematics`), `kinematics_crba` = it + [`dynamics::crba`], `kinematics_crba_bias`
//! = those + [`dynamics::bias_forces`] (RNEA at q̇, q̈ = 0). `site_jacobian` is [`dynamics::jacobian_site`] (the
//! Panda, which has no site: [`dynamics::jacobian_body`] of its hand) at the kinematics of the last state: its
//! arithmetic does not depend on the state's values. Criterion reports ns per call (the copy included).
//!
//! `cargo bench --bench step` (add `--features mujoco` for the side-by-side figures). The groups' setups (the
//! moving case's 20,000-step check, the contact scenes' warm-ups) run whatever criterion's filter; for a
//! profile of one case, `IMPEDANCE_BENCH_ONLY=box_stack_10,panda` (a comma-separated list of group or scene
//! names) skips the setups and benches of everything else.

use criterion::{Criterion, criterion_group, criterion_main};
use impedance_lab::dynamics::{self, Engine};
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::sim::Simulator;
use std::hint::black_box;
use std::path::Path;

const MODEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/baxter/baxter.xml");
const PANDA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../shared/assets/menagerie_models/franka_emika_panda/panda.xml"
);
/// Panda's home posture (its keyframe, rounded to π/2 and π/4): arm joints, then the gripper's opening (its
/// tendon servo's control).
const PANDA_HOME: [f64; 8] = [
    0.0,
    0.0,
    0.0,
    -std::f64::consts::FRAC_PI_2,
    0.0,
    std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_4,
    255.0,
];
const ARMS: [&str; 2] = ["right", "left"];
const ARM_JOINTS: [&str; 7] = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"];
/// The report's Fig. 3 start posture (right arm; the left arm is given separately in PARAMETERS.md).
const Q_RIGHT: [f64; 7] = [-0.511, 0.538, 1.561, 1.609, -0.009, 0.590, -0.017];
const Q_LEFT: [f64; 7] = [0.467, 0.542, -1.560, 1.618, 0.012, 0.575, 0.023];

/// Per-arm joint impedance about the start posture plus task-space position impedance holding the start point:
/// τ = Kq(q0 − q) − Bq q̇ + Jpᵀ(Kp(p0 − p) − Bp ṗ), Kq = 5, Bq = 7, Kp = 60, Bp = 10 (Fig. 4's gains).
struct Controller {
    qadr: [[usize; 7]; 2],
    q0: [[f64; 7]; 2],
    site: [usize; 2],
    p0: [[f64; 3]; 2],
    jacp: Vec<f64>,
    jacr: Vec<f64>,
    ctrl: Vec<f64>,
}

impl Controller {
    fn new(sim: &impl Simulator, model: &impedance_lab::Model) -> Self {
        let mut qadr = [[0; 7]; 2];
        for (a, arm) in ARMS.iter().enumerate() {
            for (k, j) in ARM_JOINTS.iter().enumerate() {
                let id = model.joint_id(&format!("{arm}_{j}")).expect("arm joint in model");
                qadr[a][k] = model.joints[id].qpos_adr;
            }
        }
        let site = [
            model.site_id("right_ee").expect("right_ee"),
            model.site_id("left_ee").expect("left_ee"),
        ];
        let p0 = [sim.site_pose(site[0]).0, sim.site_pose(site[1]).0];
        let nv = sim.nv();
        Self {
            qadr,
            q0: [Q_RIGHT, Q_LEFT],
            site,
            p0,
            jacp: vec![0.0; 3 * nv],
            jacr: vec![0.0; 3 * nv],
            ctrl: vec![0.0; sim.nu()],
        }
    }

    /// Controls for the 14 motors (model order: right s0..w2, left s0..w2), from the state after step1.
    fn update(&mut self, sim: &mut impl Simulator) {
        let nv = sim.nv();
        for a in 0..2 {
            sim.site_jacobian(self.site[a], &mut self.jacp, &mut self.jacr);
            let p = sim.site_pose(self.site[a]).0;
            let (qpos, qvel) = (sim.qpos(), sim.qvel());
            let mut f = [0.0; 3];
            for r in 0..3 {
                let pdot: f64 = (0..nv).map(|i| self.jacp[r * nv + i] * qvel[i]).sum();
                f[r] = 60.0 * (self.p0[a][r] - p[r]) - 10.0 * pdot;
            }
            for k in 0..7 {
                let i = self.qadr[a][k];
                let task: f64 = (0..3).map(|r| self.jacp[r * nv + i] * f[r]).sum();
                self.ctrl[7 * a + k] = 5.0 * (self.q0[a][k] - qpos[i]) - 7.0 * qvel[i] + task;
            }
        }
        sim.set_ctrl(&self.ctrl);
    }
}

/// Steps of one `moving` iteration (20 s at Baxter's 1 ms).
const MOVING_STEPS: usize = 20_000;
/// Offset of the moving case's second posture from the start (right arm; the left arm's s0, e0, w0, w2 mirrored).
const MOVE_OFFSET: [f64; 7] = [0.35, -0.25, 0.3, -0.45, 0.3, 0.35, 0.3];
/// Duration of each min-jerk segment (s).
const MOVE_SEGMENT: f64 = 2.0;

/// The moving case's targets: min-jerk segments back and forth between posture A (the start) and posture B, in
/// joint space and, for the task term, between the end-effector points of A and B.
struct Motion {
    qa: [[f64; 7]; 2],
    qb: [[f64; 7]; 2],
    pa: [[f64; 3]; 2],
    pb: [[f64; 3]; 2],
}

impl Motion {
    fn new(model: &impedance_lab::Model) -> Self {
        let qa = [Q_RIGHT, Q_LEFT];
        let mut qb = qa;
        for k in 0..7 {
            qb[0][k] += MOVE_OFFSET[k];
            let mirror = if matches!(k, 0 | 2 | 4 | 6) { -1.0 } else { 1.0 };
            qb[1][k] += mirror * MOVE_OFFSET[k];
        }
        let mut engine = Engine::new(model.clone());
        let site = [model.site_id("right_ee").unwrap(), model.site_id("left_ee").unwrap()];
        let mut point = |q: &[[f64; 7]; 2]| {
            set_arms(&mut engine, model, q);
            engine.step1();
            [engine.site_pose(site[0]).0, engine.site_pose(site[1]).0]
        };
        let (pa, pb) = (point(&qa), point(&qb));
        Self { qa, qb, pa, pb }
    }

    /// Set the controller's targets for time `t`.
    fn targets(&self, t: f64, ctl: &mut Controller) {
        let seg = (t / MOVE_SEGMENT).floor();
        let s = t / MOVE_SEGMENT - seg;
        let blend = s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
        // even segments go A → B, odd ones back
        let b = if seg as i64 % 2 == 0 { blend } else { 1.0 - blend };
        for a in 0..2 {
            for k in 0..7 {
                ctl.q0[a][k] = self.qa[a][k] + b * (self.qb[a][k] - self.qa[a][k]);
            }
            for r in 0..3 {
                ctl.p0[a][r] = self.pa[a][r] + b * (self.pb[a][r] - self.pa[a][r]);
            }
        }
    }
}

/// One `moving` iteration: from the start, MOVING_STEPS steps with the targets moving; `record` sees qpos after
/// each step.
fn run_moving(
    sim: &mut impl Simulator,
    model: &impedance_lab::Model,
    ctl: &mut Controller,
    motion: &Motion,
    mut record: impl FnMut(&[f64]),
) {
    start(sim, model);
    for _ in 0..MOVING_STEPS {
        sim.step1();
        motion.targets(sim.time(), ctl);
        ctl.update(sim);
        sim.step2();
        record(sim.qpos());
    }
}

fn set_arms(sim: &mut impl Simulator, model: &impedance_lab::Model, arms: &[[f64; 7]; 2]) {
    let mut q = model.qpos0();
    for (a, arm) in ARMS.iter().enumerate() {
        for (k, j) in ARM_JOINTS.iter().enumerate() {
            let id = model.joint_id(&format!("{arm}_{j}")).expect("arm joint");
            q[model.joints[id].qpos_adr] = arms[a][k];
        }
    }
    sim.set_state(0.0, &q, &vec![0.0; model.nv]);
}

fn start(sim: &mut impl Simulator, model: &impedance_lab::Model) {
    let mut q = model.qpos0();
    for (a, arm) in ARMS.iter().enumerate() {
        for (k, j) in ARM_JOINTS.iter().enumerate() {
            let id = model.joint_id(&format!("{arm}_{j}")).expect("arm joint");
            q[model.joints[id].qpos_adr] = if a == 0 { Q_RIGHT[k] } else { Q_LEFT[k] };
        }
    }
    sim.set_state(0.0, &q, &vec![0.0; model.nv]);
}

fn benches(c: &mut Criterion) {
    let model = load_file(Path::new(MODEL), &LoadOptions::default())
        .expect("Baxter model loads")
        .model;
    let mut engine = Engine::new(model.clone());
    start(&mut engine, &model);

    let mut g = c.benchmark_group("step");
    g.bench_function("ours/zero_torque", |b| b.iter(|| engine.step()));
    start(&mut engine, &model);
    let mut ctl = Controller::new(&engine, &model);
    g.bench_function("ours/impedance", |b| {
        b.iter(|| {
            engine.step1();
            ctl.update(&mut engine);
            engine.step2();
        })
    });
    #[cfg(feature = "mujoco")]
    {
        let meshes = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/baxter/meshes"));
        let mut mj = impedance_lab::mujoco::MujocoSim::load(Path::new(MODEL), Some(meshes)).expect("MuJoCo loads");
        start(&mut mj, &model);
        g.bench_function("mujoco/zero_torque", |b| b.iter(|| mj.step()));
        start(&mut mj, &model);
        let mut ctl = Controller::new(&mj, &model);
        g.bench_function("mujoco/impedance", |b| {
            b.iter(|| {
                mj.step1();
                ctl.update(&mut mj);
                mj.step2();
            })
        });
    }
    g.finish();
    moving(c, &model);

    if Path::new(PANDA).exists() {
        panda(c);
    }

    let mut g = c.benchmark_group("algorithm");
    let (m, mut d) = (&engine.model, engine.data.clone());
    let nv = m.nv;
    let (mut jacp, mut jacr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
    let site = m.site_id("right_ee").expect("right_ee");
    g.bench_function("forward_kinematics", |b| {
        b.iter(|| dynamics::forward_kinematics(m, &mut d))
    });
    g.bench_function("crba", |b| b.iter(|| dynamics::crba(m, &mut d)));
    g.bench_function("rnea_bias", |b| b.iter(|| dynamics::bias_forces(m, &mut d)));
    g.bench_function("jacobian_site", |b| {
        b.iter(|| dynamics::jacobian_site(m, &d, black_box(site), &mut jacp, &mut jacr))
    });
    g.bench_function("forward_dynamics", |b| b.iter(|| dynamics::forward(m, &mut d)));
    g.finish();
}

/// Both arms moving for 20,000 steps (`step_moving/*/moving`), ours then MuJoCo's, whose trajectory is checked
/// against ours before it is timed. Criterion's throughput is per step.
/// Whether the group or scene `name` is wanted: `IMPEDANCE_BENCH_ONLY` unset, or `name` one of its entries.
pub(crate) fn wanted(name: &str) -> bool {
    std::env::var("IMPEDANCE_BENCH_ONLY").map_or(true, |only| only.split(',').any(|w| w.trim() == name))
}

fn moving(c: &mut Criterion, model: &impedance_lab::Model) {
    if !wanted("step_moving") {
        return;
    }
    let motion = Motion::new(model);
    let mut engine = Engine::new(model.clone());
    start(&mut engine, model);
    let mut ctl = Controller::new(&engine, model);
    let mut ours = Vec::with_capacity(MOVING_STEPS * model.nq);
    run_moving(&mut engine, model, &mut ctl, &motion, |q| ours.extend_from_slice(q));
    // the arms do move: the widest excursion of any joint from the start is far beyond the tolerance
    let excursion = (0..model.nq)
        .map(|i| {
            (0..MOVING_STEPS)
                .map(|s| (ours[s * model.nq + i] - ours[i]).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    assert!(excursion > 0.1, "moving case barely moves: {excursion}");
    let mut g = c.benchmark_group("step_moving");
    g.sample_size(10);
    g.throughput(criterion::Throughput::Elements(MOVING_STEPS as u64));
    g.bench_function("ours/moving", |b| {
        b.iter(|| run_moving(&mut engine, model, &mut ctl, &motion, |q| _ = black_box(q)))
    });
    #[cfg(feature = "mujoco")]
    {
        let meshes = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/baxter/meshes"));
        let mut mj = impedance_lab::mujoco::MujocoSim::load(Path::new(MODEL), Some(meshes)).expect("MuJoCo loads");
        start(&mut mj, model);
        let mut ctl = Controller::new(&mj, model);
        let (mut worst, mut s) = (0.0f64, 0);
        run_moving(&mut mj, model, &mut ctl, &motion, |q| {
            for (i, x) in q.iter().enumerate() {
                worst = worst.max((x - ours[s * model.nq + i]).abs());
            }
            s += 1;
        });
        assert!(worst <= 1e-5, "moving case: ours and MuJoCo differ by {worst:e} rad");
        eprintln!("step_moving: ours vs MuJoCo, largest qpos difference over {MOVING_STEPS} steps {worst:.2e} rad");
        g.bench_function("mujoco/moving", |b| {
            b.iter(|| run_moving(&mut mj, model, &mut ctl, &motion, |q| _ = black_box(q)))
        });
    }
    g.finish();
}

/// One step of the Panda with its hand, its servos holding the home posture.
fn panda(c: &mut Criterion) {
    if !wanted("panda") {
        return;
    }
    let model = load_file(Path::new(PANDA), &LoadOptions::default())
        .expect("Panda loads")
        .model;
    let mut g = c.benchmark_group("panda");
    let mut engine = Engine::new(model.clone());
    engine.set_ctrl(&PANDA_HOME);
    g.bench_function("ours/servo_hold", |b| b.iter(|| engine.step()));
    #[cfg(feature = "mujoco")]
    {
        use impedance_lab::mujoco::MujocoSim;
        let mut mj = MujocoSim::load(Path::new(PANDA), None).expect("MuJoCo loads the Panda");
        mj.set_ctrl(&PANDA_HOME);
        g.bench_function("mujoco/servo_hold", |b| b.iter(|| mj.step()));
    }
    g.finish();
}

/// Kernel costs over 10⁵ random states (see the module docs for the method).
fn kernels(c: &mut Criterion) {
    const STATES: usize = 100_000;
    let shared = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");
    let robots = [
        ("panda", PANDA.to_string(), "hand", false),
        (
            "iiwa14",
            format!("{shared}/kuka_iiwa_14/iiwa14.xml"),
            "attachment_site",
            true,
        ),
        ("baxter", MODEL.to_string(), "right_ee", true),
    ];
    for (name, file, frame, is_site) in robots {
        if !Path::new(&file).exists() {
            eprintln!("kernel/{name}: {file} not found; skipped");
            continue;
        }
        let model = load_file(Path::new(&file), &LoadOptions::default())
            .expect("model loads")
            .model;
        let (nq, nv) = (model.nq, model.nv);
        let mut rng = fastrand::Rng::with_seed(20_261_224);
        let mut qpos = Vec::with_capacity(STATES * nq);
        let mut qvel = Vec::with_capacity(STATES * nv);
        for _ in 0..STATES {
            let mut q = model.qpos0();
            for jnt in &model.joints {
                let (lo, hi) = jnt.range.unwrap_or((-std::f64::consts::PI, std::f64::consts::PI));
                if jnt.qpos_range().len() == 1 {
                    q[jnt.qpos_adr] = lo + (hi - lo) * rng.f64();
                }
            }
            qpos.extend_from_slice(&q);
            qvel.extend((0..nv).map(|_| 2.0 * rng.f64() - 1.0));
        }
        let mut d = dynamics::Data::new(&model);
        let m = &model;
        let mut g = c.benchmark_group(format!("kernel/{name}"));
        let mut k = 0;
        let mut next = move |d: &mut dynamics::Data, with_qvel: bool| {
            k = if k + 1 == STATES { 0 } else { k + 1 };
            d.qpos.copy_from_slice(&qpos[k * nq..(k + 1) * nq]);
            if with_qvel {
                d.qvel.copy_from_slice(&qvel[k * nv..(k + 1) * nv]);
            }
        };
        g.bench_function("kinematics", |b| {
            b.iter(|| {
                next(&mut d, false);
                dynamics::body_kinematics(m, &mut d);
            })
        });
        g.bench_function("kinematics_crba", |b| {
            b.iter(|| {
                next(&mut d, false);
                dynamics::body_kinematics(m, &mut d);
                dynamics::crba(m, &mut d);
            })
        });
        g.bench_function("kinematics_crba_bias", |b| {
            b.iter(|| {
                next(&mut d, true);
                dynamics::body_kinematics(m, &mut d);
                dynamics::crba(m, &mut d);
                dynamics::bias_forces(m, &mut d);
            })
        });
        dynamics::forward_kinematics(m, &mut d);
        let (mut jacp, mut jacr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
        if is_site {
            let site = m.site_id(frame).expect("site");
            g.bench_function("site_jacobian", |b| {
                b.iter(|| dynamics::jacobian_site(m, &d, black_box(site), &mut jacp, &mut jacr))
            });
        } else {
            let body = m.body_id(frame).expect("body");
            g.bench_function("site_jacobian", |b| {
                b.iter(|| dynamics::jacobian_body(m, &d, black_box(body), &mut jacp, &mut jacr))
            });
        }
        g.finish();
    }
}

#[path = "support/contacts.rs"]
mod contacts;

criterion_group!(step, benches, kernels, contacts::benches);
criterion_main!(step);
