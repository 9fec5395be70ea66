//! Pins that for every pair of geom types MuJoCo 4.0.1 collides (plane, sphere, capsule, ellipsoid, cylinder,
//! box, a convex mesh and a non-convex one), `collision::narrow::collide` fed MuJoCo's geom poses and our
//! loaded sizes and hulls gives MuJoCo's contacts: the same number, in the same order, each distance, point and
//! full contact frame within 1e-12 — with multi-contact (`multiccd`) off and on, with and without a margin, at
//! seeded random poses (many penetrating, some within the margin, some apart); that our meshes' collision
//! data (vertices, hull graph, seeds, polygons) are MuJoCo's; and that in the six Menagerie scenes every nearby
//! geom pair collides as MuJoCo's narrow phase does (meshes whose hull is not yet MuJoCo's listed and left out).
#![cfg(feature = "mujoco")]

mod support;

use support::hulls::{compare_hull, hull_known_to_differ};

use impedance_lab::collision::narrow::{CollisionGeom, CollisionScratch, collide};
use impedance_lab::collision::{ContactBuffer, GeomPose};
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::model::GeomKind;
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use nalgebra::{Matrix3, Vector3};
use std::path::PathBuf;

const TOL: f64 = 1e-12;
/// Random poses per scene and variant (`COLLIDERS_STATES` overrides, for longer searches).
const STATES: usize = 250;

fn states() -> usize {
    std::env::var("COLLIDERS_STATES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(STATES)
}
/// `mjDSBL_MULTICCD`.
const DSBL_MULTICCD: i32 = 1 << 19;

const TYPES: [&str; 8] = [
    "plane",
    "sphere",
    "capsule",
    "ellipsoid",
    "cylinder",
    "box",
    "convex",
    "dented",
];

fn scene(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/contact_pairs")).join(format!("{name}.xml"))
}

fn scenes() -> Vec<String> {
    let mut v = Vec::new();
    for (i, a) in TYPES.iter().enumerate() {
        for b in &TYPES[i..] {
            if !(*a == "plane" && *b == "plane") {
                v.push(format!("{a}_{b}"));
            }
        }
    }
    v
}

#[derive(Debug, Default, Clone, Copy)]
struct Worst {
    states: usize,
    touching: usize,
    contacts: usize,
    /// States MuJoCo's broad phase rejected though its narrow phase (and ours) touch.
    broadphase: usize,
    dist: f64,
    pos: f64,
    frame: f64,
}

impl Worst {
    fn merge(&mut self, o: &Worst) {
        self.states += o.states;
        self.touching += o.touching;
        self.contacts += o.contacts;
        self.broadphase += o.broadphase;
        self.dist = self.dist.max(o.dist);
        self.pos = self.pos.max(o.pos);
        self.frame = self.frame.max(o.frame);
    }
}

fn quat(rng: &mut fastrand::Rng) -> [f64; 4] {
    loop {
        let q: [f64; 4] = std::array::from_fn(|_| 2.0 * rng.f64() - 1.0);
        let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
        if n > 0.1 && n <= 1.0 {
            return q.map(|x| x / n);
        }
    }
}

fn unit(rng: &mut fastrand::Rng) -> [f64; 3] {
    let q = quat(rng);
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt().max(1e-9);
    [q[0] / n, q[1] / n, q[2] / n]
}

/// Geom `g` of `model` as the narrow phase takes it, at MuJoCo's pose (`geom_xpos`, `geom_xmat`).
fn collision_geom<'a>(
    model: &'a impedance_lab::model::Model,
    xpos: &[f64],
    xmat: &[f64],
    g: usize,
) -> CollisionGeom<'a> {
    let m = &xmat[9 * g..9 * g + 9];
    let geom = &model.geoms[g];
    CollisionGeom {
        kind: geom.kind,
        pose: GeomPose {
            pos_m: Vector3::new(xpos[3 * g], xpos[3 * g + 1], xpos[3 * g + 2]),
            rot: Matrix3::new(m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8]),
            size: Vector3::from(geom.size),
        },
        hull: geom.mesh.and_then(|k| model.meshes[k].hull.as_deref()),
    }
}

/// Diagnostics: append a mismatching state to `$COLLIDERS_DUMP/{scene}.txt` (variant, qpos, GJK/EPA statistics).
fn dump(name: &str, multiccd: bool, margin: f64, q: &[f64], stats: (usize, usize, i32, usize)) {
    use std::io::Write;
    if let Ok(dir) = std::env::var("COLLIDERS_DUMP")
        && let Ok(mut f) = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(format!("{dir}/{name}.txt"))
    {
        let _ = writeln!(f, "{multiccd} {margin} {q:?} {stats:?}");
    }
}

/// One scene under one variant: the worst errors, or the first mismatches described.
fn run(name: &str, seed: u64, multiccd: bool, margin: f64) -> Result<Worst, Vec<String>> {
    let path = scene(name);
    let mut theirs = MujocoSim::load(&path, None).expect("MuJoCo loads the scene");
    let loaded = load_file(&path, &LoadOptions::default()).expect("we load the scene");
    let model = &loaded.model;
    assert_eq!(model.geoms.len(), theirs.ngeom(), "{name}: geom count");
    let flags = theirs.disableflags() & !DSBL_MULTICCD;
    theirs.set_disableflags(if multiccd { flags } else { flags | DSBL_MULTICCD });
    theirs.set_geom_margin(0, margin);
    let mut opt = model.opt.contact.clone();
    opt.multiccd_enabled = multiccd;
    opt.ccd_iterations = theirs.ccd_iterations();
    opt.ccd_tolerance = theirs.ccd_tolerance();
    let mut scratch = CollisionScratch::for_model(model);
    let mut out = ContactBuffer::with_capacity(64);
    let sizes = theirs.geom_size().to_vec();
    for (g, geom) in model.geoms.iter().enumerate().filter(|(_, g)| g.kind != GeomKind::Mesh) {
        for k in 0..3 {
            assert_eq!(geom.size[k], sizes[3 * g + k], "{name}: geom {g} size[{k}]");
        }
    }
    let rbound = theirs.geom_rbound().to_vec();
    let plane = model.geoms[0].kind == GeomKind::Plane;
    let mut rng = fastrand::Rng::with_seed(seed);
    let mut worst = Worst::default();
    let mut errors = Vec::new();
    let nq = theirs.nq();
    for state in 0..states() {
        let mut q = vec![0.0; nq];
        if plane {
            // the free body above, on or through the tilted plane
            let n = {
                let m = &theirs.geom_xmat()[0..9];
                [m[2], m[5], m[8]]
            };
            let r = rbound[1];
            let h = r * (1.5 * rng.f64() - 0.45) + margin * rng.f64();
            let t = [
                0.1 * (rng.f64() - 0.5),
                0.1 * (rng.f64() - 0.5),
                0.1 * (rng.f64() - 0.5),
            ];
            let tn = t[0] * n[0] + t[1] * n[1] + t[2] * n[2];
            for k in 0..3 {
                q[k] = t[k] - tn * n[k] + h * n[k];
            }
            q[3..7].copy_from_slice(&quat(&mut rng));
        } else {
            let p1: [f64; 3] = std::array::from_fn(|_| 0.04 * (rng.f64() - 0.5));
            let d = unit(&mut rng);
            let s = 0.15 + 0.9 * rng.f64();
            let reach = (rbound[0] + rbound[1]) * s + margin * rng.f64();
            q[0..3].copy_from_slice(&p1);
            q[3..7].copy_from_slice(&quat(&mut rng));
            for k in 0..3 {
                q[7 + k] = p1[k] + reach * d[k];
            }
            q[10..14].copy_from_slice(&quat(&mut rng));
        }
        theirs.set_state(0.0, &q, &vec![0.0; theirs.nv()]);
        theirs.forward();
        let mj = theirs.contacts();
        let (xpos, xmat) = (theirs.geom_xpos().to_vec(), theirs.geom_xmat().to_vec());
        let geom = |g: usize| collision_geom(model, &xpos, &xmat, g);
        let (a, b) = if (model.geoms[0].kind as u8) <= (model.geoms[1].kind as u8) {
            (0, 1)
        } else {
            (1, 0)
        };
        out.clear();
        let n = collide(&geom(a), &geom(b), margin, &opt, &mut scratch, &mut out);
        let ours = out.as_slice();
        worst.states += 1;
        worst.touching += usize::from(!mj.is_empty());
        worst.contacts += mj.len();
        if mj.is_empty() && n > 0 {
            // MuJoCo's broad phase (bounding spheres, then boxes) may reject a pair its narrow phase would touch:
            // then compare with the narrow-phase function itself
            let raw = theirs.narrow_phase(a, b, margin).expect("MuJoCo collides the pair");
            let same = raw.len() == n
                && raw.iter().zip(ours).all(|(r, o)| {
                    (r.dist - o.dist_m).abs() <= TOL
                        && (0..3)
                            .all(|k| (r.pos[k] - o.pos_m[k]).abs() <= TOL && (r.normal[k] - o.normal[k]).abs() <= TOL)
                });
            if same {
                worst.broadphase += 1;
                continue;
            }
        }
        if n != mj.len() || ours.len() != mj.len() {
            dump(name, multiccd, margin, &q, scratch.debug_stats());
            if errors.len() < 6 {
                errors.push(format!(
                    "{name} (multiccd {multiccd}, margin {margin}) state {state}: MuJoCo {} contacts, ours {n}: \
                     MuJoCo {:?}, ours {:?}",
                    mj.len(),
                    mj.iter().map(|c| (c.dist, c.pos)).collect::<Vec<_>>(),
                    ours.iter().map(|c| (c.dist_m, c.pos_m)).collect::<Vec<_>>()
                ));
            }
            continue;
        }
        for (i, (m, o)) in mj.iter().zip(ours).enumerate() {
            if m.geom != [a, b] && errors.len() < 6 {
                errors.push(format!(
                    "{name} state {state}: MuJoCo's contact {i} is of geoms {:?}",
                    m.geom
                ));
            }
            let ed = (m.dist - o.dist_m).abs();
            let ep = (0..3).map(|k| (m.pos[k] - o.pos_m[k]).abs()).fold(0.0, f64::max);
            let f = o.frame();
            let ef = (0..9).map(|k| (m.frame[k] - f[k]).abs()).fold(0.0, f64::max);
            worst.dist = worst.dist.max(ed);
            worst.pos = worst.pos.max(ep);
            worst.frame = worst.frame.max(ef);
            if !(ed <= TOL && ep <= TOL && ef <= TOL) {
                dump(name, multiccd, margin, &q, scratch.debug_stats());
            }
            if !(ed <= TOL && ep <= TOL && ef <= TOL) && errors.len() < 6 {
                errors.push(format!(
                    "{name} (multiccd {multiccd}, margin {margin}) state {state} contact {i}: dist {ed:.1e} pos \
                     {ep:.1e} frame {ef:.1e} (MuJoCo {} {:?} {:?}; ours {} {:?} {:?})",
                    m.dist, m.pos, m.frame, o.dist_m, o.pos_m, f
                ));
            }
        }
    }
    if errors.is_empty() { Ok(worst) } else { Err(errors) }
}

#[test]
fn every_collider_gives_mujocos_contacts() {
    let mut failures = Vec::new();
    let mut families: std::collections::BTreeMap<String, Worst> = Default::default();
    for (s, name) in scenes().iter().enumerate() {
        let mut total = Worst::default();
        let m: f64 = std::env::var("COLLIDERS_MARGIN")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(0.01);
        for (v, (multiccd, margin)) in [(false, 0.0), (true, 0.0), (false, m), (true, m)].iter().enumerate() {
            let seed0: u64 = std::env::var("COLLIDERS_SEED")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(1000);
            match run(name, seed0 + 10 * s as u64 + v as u64, *multiccd, *margin) {
                Ok(w) => total.merge(&w),
                Err(e) => failures.extend(e),
            }
        }
        eprintln!(
            "{name:20} {:4} states, {:4} touching, {:5} contacts, {} broad-phase rejections; max error dist {:.1e} pos \
             {:.1e} frame {:.1e}",
            total.states, total.touching, total.contacts, total.broadphase, total.dist, total.pos, total.frame
        );
        families.entry(name.clone()).or_default().merge(&total);
    }
    for f in &failures {
        eprintln!("{f}");
    }
    assert!(failures.is_empty(), "{} mismatches (first shown above)", failures.len());
    for (name, w) in &families {
        assert!(w.touching > 0, "{name}: no state touched");
    }
}

/// Our meshes' collision data are MuJoCo's: processed vertices, hull graph (vertex order, neighbour lists,
/// triangles), hill-climb seeds, polygons (order, starting vertex, normals to 1e-12) and the vertex-to-polygon map.
#[test]
fn mesh_hulls_are_mujocos() {
    for name in ["plane_convex", "plane_dented"] {
        let path = scene(name);
        let theirs = MujocoSim::load(&path, None).expect("MuJoCo loads");
        let loaded = load_file(&path, &LoadOptions::default()).expect("loads");
        if let Err(e) = compare_hull(&theirs, &loaded.model, 0) {
            panic!("{name}: {e}");
        }
    }
}

/// The Menagerie scenes in `../shared/assets/menagerie_models`.
fn menagerie(scene: &str) -> PathBuf {
    PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/assets/menagerie_models"
    ))
    .join(scene)
}

const MENAGERIE: [&str; 6] = [
    "kuka_iiwa_14/scene.xml",
    "franka_emika_panda/scene.xml",
    "ufactory_xarm7/scene.xml",
    "kinova_gen3/scene.xml",
    "robotiq_2f85/scene.xml",
    "aloha/scene.xml",
];

/// Every collision mesh of the six Menagerie scenes has MuJoCo's collision data, except those listed in
/// `HULLS_NOT_YET_MUJOCOS` (each of which must still differ, so that the list only shrinks).
#[test]
fn menagerie_mesh_hulls_are_mujocos() {
    let mut failures = Vec::new();
    let (mut checked, mut same) = (0, 0);
    for scene in MENAGERIE {
        let path = menagerie(scene);
        let theirs = MujocoSim::load(&path, None).expect("MuJoCo loads");
        let loaded = load_file(&path, &LoadOptions::default()).expect("loads");
        let model = &loaded.model;
        for (k, mesh) in model.meshes.iter().enumerate() {
            // MuJoCo builds hulls only for meshes that collide
            if theirs.mesh_collision(k).is_none_or(|m| m.graph.len() < 2) {
                continue;
            }
            checked += 1;
            match (compare_hull(&theirs, model, k), hull_known_to_differ(scene, model, k)) {
                (Ok(()), false) => same += 1,
                (Ok(()), true) => failures.push(format!(
                    "{scene} mesh {k} ({}): now MuJoCo's; take it off HULLS_NOT_YET_MUJOCOS",
                    mesh.name
                )),
                (Err(e), false) => failures.push(format!("{scene} mesh {k} ({}): {e}", mesh.name)),
                (Err(_), true) => {}
            }
        }
    }
    eprintln!("{same} of {checked} Menagerie collision meshes have MuJoCo's hull data");
    for f in &failures {
        eprintln!("{f}");
    }
    assert!(checked > 50, "only {checked} meshes with hulls");
    assert!(failures.is_empty(), "{} meshes", failures.len());
}

/// In the six Menagerie scenes, at their keyframes and at seeded random joint states, every pair of collidable
/// geoms of different bodies whose bounding spheres meet: our narrow phase on MuJoCo's geom poses gives MuJoCo's
/// narrow phase's contacts (count, order, distance, point and normal within 1e-12) — where each mesh among them
/// has MuJoCo's hull (see [`menagerie_mesh_hulls_are_mujocos`]).
#[test]
fn menagerie_geom_pairs_give_mujocos_contacts() {
    let mut failures = Vec::new();
    let mut total = 0;
    for (s, scene) in MENAGERIE.iter().enumerate() {
        let path = menagerie(scene);
        let mut theirs = MujocoSim::load(&path, None).expect("MuJoCo loads");
        let loaded = load_file(&path, &LoadOptions::default()).expect("loads");
        let model = &loaded.model;
        let opt = model.opt.contact.clone();
        let mut scratch = CollisionScratch::for_model(model);
        let mut out = ContactBuffer::with_capacity(64);
        let rbound = theirs.geom_rbound().to_vec();
        let bodies = theirs.geom_bodyid().to_vec();
        let same_hull: Vec<bool> = (0..model.meshes.len())
            .map(|k| compare_hull(&theirs, model, k).is_ok())
            .collect();
        let collidable: Vec<usize> = (0..model.geoms.len())
            .filter(|&g| model.geoms[g].contype != 0 || model.geoms[g].conaffinity != 0)
            .filter(|&g| model.geoms[g].mesh.is_none_or(|k| same_hull[k]))
            .collect();
        let mut rng = fastrand::Rng::with_seed(77 + s as u64);
        let mut states: Vec<Vec<f64>> = model.keyframes.iter().map(|k| k.qpos.clone()).collect();
        while states.len() < 200 {
            let mut q = vec![0.0; theirs.nq()];
            for j in theirs.joints() {
                let a = j.qpos_adr;
                match j.kind {
                    0 => {
                        for k in 0..3 {
                            q[a + k] = 0.6 * rng.f64() - 0.3 + if k == 2 { 0.3 } else { 0.0 };
                        }
                        let u: [f64; 4] = std::array::from_fn(|_| rng.f64() - 0.5);
                        let n = u.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-9);
                        q[a + 3..a + 7].copy_from_slice(&u.map(|x| x / n));
                    }
                    1 => q[a..a + 4].copy_from_slice(&quat(&mut rng)),
                    _ => {
                        let (l, h) = j.range.unwrap_or((-1.0, 1.0));
                        q[a] = l + (h - l) * rng.f64();
                    }
                }
            }
            states.push(q);
        }
        let (mut pairs, mut contacts) = (0, 0);
        for (st, q) in states.iter().enumerate() {
            theirs.set_state(0.0, q, &vec![0.0; theirs.nv()]);
            theirs.forward();
            let (xpos, xmat) = (theirs.geom_xpos().to_vec(), theirs.geom_xmat().to_vec());
            let geom = |g: usize| collision_geom(model, &xpos, &xmat, g);
            for (i, &g1) in collidable.iter().enumerate() {
                for &g2 in &collidable[i + 1..] {
                    if bodies[g1] == bodies[g2] {
                        continue;
                    }
                    let (k1, k2) = (model.geoms[g1].kind, model.geoms[g2].kind);
                    if k1 == GeomKind::Plane && k2 == GeomKind::Plane {
                        continue;
                    }
                    let d = (0..3)
                        .map(|k| (xpos[3 * g1 + k] - xpos[3 * g2 + k]).powi(2))
                        .sum::<f64>()
                        .sqrt();
                    let plane = k1 == GeomKind::Plane || k2 == GeomKind::Plane;
                    if !plane && d > rbound[g1] + rbound[g2] {
                        continue;
                    }
                    let (a, b) = if (k1 as u8) <= (k2 as u8) { (g1, g2) } else { (g2, g1) };
                    let margin = model.geoms[a].contact.margin_m + model.geoms[b].contact.margin_m;
                    let Some(mj) = theirs.narrow_phase(a, b, margin) else {
                        continue;
                    };
                    out.clear();
                    let n = collide(&geom(a), &geom(b), margin, &opt, &mut scratch, &mut out);
                    pairs += 1;
                    contacts += mj.len();
                    let ours = out.as_slice();
                    let what = || {
                        let label = |g: usize| {
                            let geom = &model.geoms[g];
                            match geom.mesh {
                                Some(k) => format!("mesh:{}", model.meshes[k].name),
                                None => format!("{:?}", geom.kind),
                            }
                        };
                        format!("{scene} state {st} geoms {a} {b} {} {} ::", label(a), label(b))
                    };
                    if n != mj.len() {
                        failures.push(format!(
                            "{}: MuJoCo {} contacts, ours {n}: MuJoCo {:?}, ours {:?}",
                            what(),
                            mj.len(),
                            mj.iter().map(|c| (c.dist, c.pos)).collect::<Vec<_>>(),
                            ours.iter().map(|c| (c.dist_m, c.pos_m)).collect::<Vec<_>>()
                        ));
                        continue;
                    }
                    for (i, (m, o)) in mj.iter().zip(ours).enumerate() {
                        let ed = (m.dist - o.dist_m).abs();
                        let ep = (0..3).map(|k| (m.pos[k] - o.pos_m[k]).abs()).fold(0.0, f64::max);
                        let en = (0..3).map(|k| (m.normal[k] - o.normal[k]).abs()).fold(0.0, f64::max);
                        if !(ed <= TOL && ep <= TOL && en <= TOL) {
                            failures.push(format!(
                                "{} contact {i}: dist {ed:.1e} pos {ep:.1e} normal {en:.1e} (MuJoCo {} {:?} {:?}; \
                                 ours {} {:?} {:?})",
                                what(),
                                m.dist,
                                m.pos,
                                m.normal,
                                o.dist_m,
                                o.pos_m,
                                o.normal
                            ));
                        }
                    }
                }
            }
        }
        eprintln!("{scene}: {} states, {pairs} pairs, {contacts} contacts", states.len());
        total += contacts;
    }
    let show = std::env::var("COLLIDERS_SHOW")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30);
    for f in failures.iter().take(show) {
        eprintln!("{f}");
    }
    assert!(failures.is_empty(), "{} mismatches (first shown above)", failures.len());
    assert!(total > 15_000, "only {total} contacts compared");
}

/// Diagnostics (`COLLIDERS_STATE=scene:line`): our contacts on a dumped state (`COLLIDERS_DUMP`).
#[test]
#[ignore]
fn debug_dumped_state() {
    let Ok(spec) = std::env::var("COLLIDERS_STATE") else {
        return;
    };
    let (name, line) = spec.split_once(':').unwrap();
    let text = std::fs::read_to_string(format!("/tmp/dump/{name}.txt")).unwrap();
    let l = text.lines().nth(line.parse().unwrap()).unwrap();
    let mut words = l.split(' ');
    let multiccd: bool = words.next().unwrap().parse().unwrap();
    let margin: f64 = words.next().unwrap().parse().unwrap();
    let q: Vec<f64> = l[l.find('[').unwrap() + 1..l.find(']').unwrap()]
        .split(',')
        .map(|x| x.trim().parse().unwrap())
        .collect();
    let path = scene(name);
    let mut theirs = MujocoSim::load(&path, None).unwrap();
    let loaded = load_file(&path, &LoadOptions::default()).unwrap();
    let model = &loaded.model;
    let flags = theirs.disableflags() & !DSBL_MULTICCD;
    theirs.set_disableflags(if multiccd { flags } else { flags | DSBL_MULTICCD });
    theirs.set_geom_margin(0, margin);
    let mut opt = model.opt.contact.clone();
    opt.multiccd_enabled = multiccd;
    opt.ccd_iterations = theirs.ccd_iterations();
    opt.ccd_tolerance = theirs.ccd_tolerance();
    theirs.set_state(0.0, &q, &vec![0.0; theirs.nv()]);
    theirs.forward();
    let (xpos, xmat) = (theirs.geom_xpos().to_vec(), theirs.geom_xmat().to_vec());
    let geom = |g: usize| collision_geom(model, &xpos, &xmat, g);
    let mut scratch = CollisionScratch::for_model(model);
    let mut out = ContactBuffer::with_capacity(64);
    let n = collide(&geom(0), &geom(1), margin, &opt, &mut scratch, &mut out);
    println!("ours {n}: {:?}", scratch.debug_stats());
    for c in out.as_slice() {
        println!("  {:?} {:?}", c.dist_m, c.pos_m);
    }
    println!("MuJoCo:");
    for c in theirs.contacts() {
        println!("  {:?} {:?}", c.dist, c.pos);
    }
}
