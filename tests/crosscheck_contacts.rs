//! With contacts on, our collision driver and contact rows agree with MuJoCo 4.0.1 at ≥ 200 seeded random states
//! per scene, most of them in contact or penetrating: the same contacts in the same order (geom pairs; within a
//! pair matched by position, since equal-depth box–box points may come in another order after a round-off
//! difference in the poses), `dist`, `pos` and the contact frame ≤ 1e-12, the mixed parameters exactly, and — with MuJoCo's solver at tolerance
//! 1e-15 — every row's residual, regulariser and reference acceleration, `efc_force`, `qfrc_constraint` and
//! `qacc` ≤ 1e-8 relative.
#![cfg(feature = "mujoco")]

mod support;

use support::compare::rel_err_floor1 as rel_err;
use support::hulls::compare_hull;
use support::states::unit_quaternion;

use impedance_lab::dynamics::Engine;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use std::path::{Path, PathBuf};

/// Contact geometry (m, and unit vectors).
const GEOM_TOL: f64 = 1e-12;
/// Rows, forces and accelerations, relative to the largest of MuJoCo's values (absolute below 1).
const FORCE_REL_TOL: f64 = 1e-8;
/// Seeded random states per scene.
const STATES: usize = 200;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/contact")
        .join(name)
}

/// A state with every free body's centre in `lo..hi` (so that bodies crowd each other and the floor), random
/// orientations and velocities within ±1.
fn crowded_state(sim: &MujocoSim, lo: [f64; 3], hi: [f64; 3], rng: &mut fastrand::Rng) -> (Vec<f64>, Vec<f64>) {
    let mut qpos = vec![0.0; sim.nq()];
    for j in sim.joints() {
        let a = j.qpos_adr;
        match j.kind {
            0 => {
                for k in 0..3 {
                    qpos[a + k] = lo[k] + (hi[k] - lo[k]) * rng.f64();
                }
                qpos[a + 3..a + 7].copy_from_slice(&unit_quaternion(rng));
            }
            1 => qpos[a..a + 4].copy_from_slice(&unit_quaternion(rng)),
            _ => {
                let (l, h) = j.range.unwrap_or((-1.0, 1.0));
                qpos[a] = l + (h - l) * rng.f64();
            }
        }
    }
    let qvel = (0..sim.nv()).map(|_| rng.f64() * 2.0 - 1.0).collect();
    (qpos, qvel)
}

struct Totals {
    states_in_contact: usize,
    contacts: usize,
    max_geom_err: f64,
    max_force_err: f64,
}

/// For each of our contacts (geom pair, dist, pos), the index of MuJoCo's contact it is: the same pair, within
/// the same run of that pair, the nearest point not yet taken (so the identity when the orders agree).
fn match_within_pairs(ours: &[([usize; 2], f64, [f64; 3])], theirs: &[([usize; 2], f64, [f64; 3])]) -> Vec<usize> {
    let mut taken = vec![false; theirs.len()];
    let mut perm = Vec::with_capacity(ours.len());
    let mut i = 0;
    while i < ours.len() {
        let g = ours[i].0;
        let end = i + ours[i..].iter().take_while(|c| c.0 == g).count();
        for (k, c) in ours.iter().enumerate().take(end).skip(i) {
            let d = |j: usize| {
                (c.1 - theirs[j].1)
                    .abs()
                    .max((0..3).map(|a| (c.2[a] - theirs[j].2[a]).abs()).fold(0.0, f64::max))
            };
            let best = (i..end.min(theirs.len()))
                .filter(|&j| !taken[j] && theirs[j].0 == g)
                .min_by(|&a, &b| d(a).total_cmp(&d(b)))
                .unwrap_or(k.min(theirs.len().saturating_sub(1)));
            taken[best] = true;
            perm.push(best);
        }
        i = end;
    }
    perm
}

/// Compare one state: contacts, rows and the constrained acceleration.
fn compare_state(ours: &Engine, theirs: &MujocoSim, label: &str, totals: &mut Totals) {
    let mine = ours.data.collisions.contacts();
    let ref_contacts = theirs.contacts();
    // geoms by name, or by body name and index when unnamed
    let geom = |g: usize| {
        theirs.geom_name(g).unwrap_or_else(|| {
            format!(
                "{}#{g}",
                theirs.body_name(theirs.geom_bodyid()[g] as usize).unwrap_or_default()
            )
        })
    };
    let names = |g: [usize; 2]| (geom(g[0]), geom(g[1]));
    let our_pairs: Vec<_> = mine.iter().map(|c| names(c.geom)).collect();
    let their_pairs: Vec<_> = ref_contacts.iter().map(|c| names(c.geom)).collect();
    assert_eq!(our_pairs, their_pairs, "{label}: contact pairs");
    assert_eq!(ours.data.collisions.dropped(), 0, "{label}: contacts dropped");
    if !mine.is_empty() {
        totals.states_in_contact += 1;
    }
    totals.contacts += mine.len();
    // Within one geom pair, equal-depth contacts of parallel faces (box–box) come out in an order that a
    // round-off difference in the geoms' poses can change: match each of ours to MuJoCo's nearest of the same
    // pair, and compare rows in that order.
    let perm = match_within_pairs(
        &mine
            .iter()
            .map(|c| (c.geom, c.dist_m, [c.pos_m.x, c.pos_m.y, c.pos_m.z]))
            .collect::<Vec<_>>(),
        &ref_contacts.iter().map(|r| (r.geom, r.dist, r.pos)).collect::<Vec<_>>(),
    );
    for (i, c) in mine.iter().enumerate() {
        let r = &ref_contacts[perm[i]];
        let what = format!("{label}: contact {i} {:?}", names(c.geom));
        let mut err = (c.dist_m - r.dist).abs();
        for k in 0..3 {
            err = err.max((c.pos_m[k] - r.pos[k]).abs());
        }
        for row in 0..3 {
            for col in 0..3 {
                err = err.max((c.frame[(row, col)] - r.frame[3 * row + col]).abs());
            }
        }
        assert!(
            err <= GEOM_TOL,
            "{what}: geometry differs by {err:e}: ours dist {} pos {:?} frame {:?}, MuJoCo {r:?}",
            c.dist_m,
            c.pos_m,
            c.frame
        );
        totals.max_geom_err = totals.max_geom_err.max(err);
        assert_eq!(c.condim.dim(), r.dim, "{what}: dim");
        assert_eq!(c.friction, r.friction, "{what}: friction");
        assert_eq!(c.solref, r.solref, "{what}: solref");
        assert_eq!(c.solreffriction, r.solreffriction, "{what}: solreffriction");
        assert_eq!(c.solimp, r.solimp, "{what}: solimp");
        assert!(
            (c.includemargin_m - r.includemargin).abs() <= 1e-15,
            "{what}: includemargin {} vs MuJoCo {}",
            c.includemargin_m,
            r.includemargin
        );
        assert_eq!(c.excluded, r.exclude != 0, "{what}: exclude");
    }
    // rows: ours are the equality/friction/limit rows then the contact rows, in MuJoCo's order
    let rows = &ours.data.efc;
    assert_eq!(rows.n, theirs.nefc(), "{label}: nefc");
    let n = rows.n;
    // MuJoCo's row of each of our rows: the same below the first contact row, then contact by contact in our order
    let elliptic = ours.model.opt.contact.cone == impedance_lab::model::Cone::Elliptic;
    let row_count = |dim: usize| match dim {
        1 => 1,
        d if elliptic => d,
        d => 2 * (d - 1),
    };
    let first = ref_contacts
        .iter()
        .filter(|r| r.efc_address >= 0)
        .map(|r| r.efc_address as usize)
        .min()
        .unwrap_or(n);
    let mut row_of: Vec<usize> = (0..first).collect();
    for &j in &perm {
        let r = &ref_contacts[j];
        if r.efc_address >= 0 {
            let a = r.efc_address as usize;
            row_of.extend(a..a + row_count(r.dim));
        }
    }
    assert_eq!(row_of.len(), n, "{label}: contact rows");
    let reorder = |v: &[f64]| row_of.iter().map(|&k| v[k]).collect::<Vec<f64>>();
    let (pos, r, aref, force) = (
        reorder(theirs.efc_pos()),
        reorder(theirs.efc_r()),
        reorder(theirs.efc_aref()),
        reorder(theirs.efc_force()),
    );
    let checks: [(&str, &[f64], &[f64]); 4] = [
        ("efc_pos", &rows.pos[..n], &pos),
        ("efc_R", &rows.r[..n], &r),
        ("efc_aref", &rows.aref[..n], &aref),
        ("efc_force", &rows.force[..n], &force),
    ];
    for (what, a, b) in checks {
        let e = rel_err(a, b);
        assert!(
            e <= FORCE_REL_TOL,
            "{label}: {what} differs by {e:e}\nours {a:?}\nMuJoCo {b:?}"
        );
        totals.max_force_err = totals.max_force_err.max(e);
    }
    if let Some(j) = theirs.efc_j_dense() {
        let nv = ours.model.nv;
        let j: Vec<f64> = row_of
            .iter()
            .flat_map(|&k| j[k * nv..(k + 1) * nv].iter().copied())
            .collect();
        let e = rel_err(&rows.jac[..n * nv], &j);
        assert!(e <= GEOM_TOL * 10.0, "{label}: efc_J differs by {e:e}");
    }
    for (what, a, b) in [
        (
            "qfrc_constraint",
            &ours.data.qfrc_constraint[..],
            theirs.qfrc_constraint(),
        ),
        ("qacc", &ours.data.qacc[..], theirs.qacc()),
    ] {
        let e = rel_err(a, b);
        assert!(
            e <= FORCE_REL_TOL,
            "{label}: {what} differs by {e:e}\nours {a:?}\nMuJoCo {b:?}"
        );
        totals.max_force_err = totals.max_force_err.max(e);
    }
}

/// Load `file` in both engines and compare them at [`STATES`] crowded random states; returns the totals.
fn crosscheck(file: &str, lo: [f64; 3], hi: [f64; 3], seed: u64) -> Totals {
    let path = data(file);
    let loaded = load_file(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("our loader: {e}"));
    let mut ours = Engine::new(loaded.model);
    let mut theirs = MujocoSim::load(&path, None).expect("MuJoCo loads the scene");
    theirs.set_solver_tolerance(1e-15, 1000);
    assert_eq!(ours.model.geoms.len(), theirs.ngeom(), "ngeom");
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut totals = Totals {
        states_in_contact: 0,
        contacts: 0,
        max_geom_err: 0.0,
        max_force_err: 0.0,
    };
    for s in 0..STATES {
        let (qpos, qvel) = crowded_state(&theirs, lo, hi, &mut rng);
        theirs.set_state(0.0, &qpos, &qvel);
        theirs.forward();
        ours.set_state(0.0, &qpos, &qvel);
        compare_state(&ours, &theirs, &format!("{file} state {s}"), &mut totals);
    }
    eprintln!(
        "{file}: {} of {STATES} states in contact, {} contacts, geometry ≤ {:e}, rows/forces ≤ {:e}",
        totals.states_in_contact, totals.contacts, totals.max_geom_err, totals.max_force_err
    );
    totals
}

#[test]
fn elliptic_cones_with_impratio_agree_with_mujoco() {
    let t = crosscheck("primitives_elliptic.xml", [-0.25, -0.25, -0.05], [0.25, 0.25, 0.25], 21);
    assert!(
        t.states_in_contact >= STATES * 3 / 4,
        "only {} states in contact",
        t.states_in_contact
    );
}

#[test]
fn primitive_pairs_resting_and_penetrating_agree_with_mujoco() {
    let t = crosscheck("primitives.xml", [-0.25, -0.25, -0.05], [0.25, 0.25, 0.25], 20);
    assert!(
        t.states_in_contact >= STATES * 3 / 4,
        "only {} states in contact",
        t.states_in_contact
    );
    assert!(t.contacts >= 3 * STATES, "only {} contacts", t.contacts);
}

/// The Menagerie scenes in `../shared/assets/menagerie_models`.
fn menagerie(scene: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/assets/menagerie_models")
        .join(scene)
}

/// At every keyframe and at random joint states inside the limits, the contacts of every geom pair whose meshes
/// have MuJoCo's hull are MuJoCo's (the same pairs in the same order, the same geometry; within a pair, as a
/// set); where every contact is of such a pair, the rows, forces and qacc agree too. Returns (states compared in
/// full, contacts compared).
fn crosscheck_scene(scene: &str, seed: u64) -> (usize, usize) {
    let path = menagerie(scene);
    let loaded = load_file(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("{scene}: our loader: {e}"));
    let mut ours = Engine::new(loaded.model);
    let mut theirs = MujocoSim::load(&path, None).expect("MuJoCo loads the scene");
    theirs.set_solver_tolerance(1e-15, 1000);
    // every pair whose meshes have MuJoCo's hull (tests/support/hulls.rs lists those that do not yet)
    let model = &ours.model;
    let same_hull: Vec<bool> = (0..model.meshes.len())
        .map(|k| compare_hull(&theirs, model, k).is_ok())
        .collect();
    let geom_ok: Vec<bool> = model
        .geoms
        .iter()
        .map(|g| g.mesh.is_none_or(|k| same_hull[k]))
        .collect();
    let supported = |g: [usize; 2]| geom_ok[g[0]] && geom_ok[g[1]];
    // bounding spheres: MuJoCo's (a mesh's from the box of its vertices, which MuJoCo takes before rounding
    // them to single precision: within 1e-6 relative)
    for (g, (&a, &b)) in ours
        .data
        .collisions
        .consts
        .geom_rbound
        .iter()
        .zip(theirs.geom_rbound())
        .enumerate()
    {
        if geom_ok[g] && a.is_finite() {
            assert!((a - b).abs() <= 1e-6 * b, "{scene}: geom {g} rbound {a} vs MuJoCo {b}");
        }
    }
    let mut states: Vec<(Vec<f64>, Vec<f64>)> = ours
        .model
        .keyframes
        .iter()
        .map(|k| (k.qpos.clone(), k.qvel.clone()))
        .collect();
    let mut rng = fastrand::Rng::with_seed(seed);
    while states.len() < STATES {
        states.push(crowded_state(&theirs, [-0.3, -0.3, 0.0], [0.3, 0.3, 0.3], &mut rng));
    }
    let (mut full, mut compared) = (0, 0);
    let mut totals = Totals {
        states_in_contact: 0,
        contacts: 0,
        max_geom_err: 0.0,
        max_force_err: 0.0,
    };
    for (s, (qpos, qvel)) in states.iter().enumerate() {
        theirs.set_state(0.0, qpos, qvel);
        theirs.forward();
        ours.set_state(0.0, qpos, qvel);
        let label = format!("{scene} state {s}");
        let theirs_all = theirs.contacts();
        // rows and forces only where every contact is of such a pair
        if theirs_all.iter().all(|c| supported(c.geom)) {
            compare_state(&ours, &theirs, &label, &mut totals);
            full += 1;
            compared += theirs_all.len();
            continue;
        }
        let theirs_kept: Vec<_> = theirs_all.iter().filter(|c| supported(c.geom)).collect();
        let mine: Vec<_> = ours
            .data
            .collisions
            .contacts()
            .iter()
            .filter(|c| supported(c.geom))
            .collect();
        let pairs = |v: &mut dyn Iterator<Item = [usize; 2]>| v.collect::<Vec<_>>();
        assert_eq!(
            pairs(&mut mine.iter().map(|c| c.geom)),
            pairs(&mut theirs_kept.iter().map(|c| c.geom)),
            "{label}: contact pairs"
        );
        // each geom pair's contacts, as a set
        let ours_c: Vec<_> = mine
            .iter()
            .map(|c| (c.geom, c.dist_m, [c.pos_m.x, c.pos_m.y, c.pos_m.z]))
            .collect();
        let theirs_c: Vec<_> = theirs_kept.iter().map(|c| (c.geom, c.dist, c.pos)).collect();
        for (k, &j) in match_within_pairs(&ours_c, &theirs_c).iter().enumerate() {
            let (g, da, pa) = ours_c[k];
            let (_, db, pb) = theirs_c[j];
            let e = (da - db)
                .abs()
                .max((0..3).map(|k| (pa[k] - pb[k]).abs()).fold(0.0, f64::max));
            assert!(
                e <= GEOM_TOL,
                "{label}: contact {g:?} differs by {e:e}: ours {da} {pa:?}, MuJoCo {db} {pb:?}"
            );
        }
        compared += theirs_kept.len();
    }
    eprintln!(
        "{scene}: {} states, {full} compared in full, {compared} contacts",
        states.len()
    );
    (full, compared)
}

#[test]
fn menagerie_scenes_contacts_agree_with_mujoco() {
    for (scene, seed) in [
        ("kuka_iiwa_14/scene.xml", 1),
        ("franka_emika_panda/scene.xml", 2),
        ("ufactory_xarm7/scene.xml", 3),
        ("kinova_gen3/scene.xml", 4),
        ("robotiq_2f85/scene.xml", 5),
        ("aloha/scene.xml", 6),
    ] {
        crosscheck_scene(scene, seed);
    }
}

/// Joint trajectories of 2 s runs (rad or m) from the same start under the same controls.
const RUN_TOL: f64 = 1e-6;

/// Run `file` for `seconds` from its initial state under constant `ctrl` in both engines, comparing qpos every
/// step; returns the largest difference and the number of steps with contacts.
fn run_both(file: &str, ctrl: &[f64], seconds: f64) -> (f64, usize) {
    let path = data(file);
    let loaded = load_file(&path, &LoadOptions::default()).unwrap_or_else(|e| panic!("our loader: {e}"));
    let mut ours = Engine::new(loaded.model);
    let mut theirs = MujocoSim::load(&path, None).expect("MuJoCo loads the scene");
    theirs.set_solver_tolerance(1e-15, 1000);
    ours.set_ctrl(ctrl);
    theirs.set_ctrl(ctrl);
    let steps = (seconds / ours.model.opt.timestep_s).round() as usize;
    let (mut worst, mut in_contact) = (0.0f64, 0);
    for s in 0..steps {
        ours.step();
        theirs.step();
        assert_eq!(ours.data.instability, None, "{file}: step {s}");
        let e = ours
            .qpos()
            .iter()
            .zip(theirs.qpos())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            e <= RUN_TOL,
            "{file}: step {s} (t = {:.3} s): qpos differs by {e:e}",
            ours.time()
        );
        worst = worst.max(e);
        in_contact += usize::from(theirs.ncon() > 0);
        assert_eq!(
            ours.data.collisions.contacts().len(),
            theirs.ncon(),
            "{file}: step {s}: contacts"
        );
    }
    eprintln!("{file}: {steps} steps, {in_contact} in contact, qpos within {worst:e}");
    (worst, in_contact)
}

#[test]
fn resting_bodies_settle_as_in_mujoco_over_two_seconds() {
    let (_, in_contact) = run_both("resting.xml", &[], 2.0);
    assert!(
        in_contact >= 900,
        "the bodies rest on the floor: {in_contact} steps in contact"
    );
}

#[test]
fn an_arm_pressing_the_floor_under_servos_follows_mujoco_over_two_seconds() {
    let (_, in_contact) = run_both("pressing.xml", &[0.6, -0.2], 2.0);
    assert!(
        in_contact >= 500,
        "the tip presses the floor: {in_contact} steps in contact"
    );
}

/// Steps over which a chaotic run must stay within [`RUN_TOL`] of MuJoCo's.
fn horizon(file: &Path, ctrl: &[f64], max_steps: usize) -> (usize, usize) {
    let loaded = load_file(file, &LoadOptions::default()).unwrap_or_else(|e| panic!("our loader: {e}"));
    let mut ours = Engine::new(loaded.model);
    let mut theirs = MujocoSim::load(file, None).expect("MuJoCo loads the scene");
    theirs.set_solver_tolerance(1e-15, 1000);
    ours.set_ctrl(ctrl);
    theirs.set_ctrl(ctrl);
    let mut first_contact = None;
    for s in 0..max_steps {
        ours.step();
        theirs.step();
        if first_contact.is_none() && theirs.ncon() > 0 {
            first_contact = Some(s);
        }
        let e = ours
            .qpos()
            .iter()
            .zip(theirs.qpos())
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        if e > RUN_TOL {
            return (s, first_contact.unwrap_or(s));
        }
    }
    (max_steps, first_contact.unwrap_or(max_steps))
}

/// Ten stacked boxes settle with box–box and box–plane contacts: chaotic (each contact's set of corners changes
/// with round-off), yet within 1e-6 of MuJoCo's over the whole 4 s it settles in (2000 steps).
#[test]
fn a_ten_box_stack_agrees_with_mujoco_over_a_stated_horizon() {
    let (steps, first) = horizon(&data("box_stack.xml"), &[], 2000);
    eprintln!("box_stack.xml: within {RUN_TOL:e} for {steps} steps (contacts from step {first})");
    assert!(first < 10, "the stack rests on its contacts from the start");
    // measured: all 2000 steps (4 s)
    assert!(steps >= 2000, "agreement for only {steps} steps");
}
