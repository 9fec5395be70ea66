//! `impedance-lab inspect MODEL --state STATES.json --json` prints, for every state, MuJoCo 4.0.1's own numbers
//! after `mj_forward` (M, qfrc_bias, qfrc_passive to 1e-10 relative; xpos, site_xpos, ten_length to 1e-12 m),
//! with the joints, bodies, sites and tendons in MuJoCo's order, and for a scene with contacts and sensors its
//! contacts, constraint forces, sensordata and cfrc_ext; a bad states file is refused naming the file and the
//! field.
#![cfg(feature = "mujoco")]

mod support;

use impedance_lab::mujoco::MujocoSim;
use impedance_lab::sim::Simulator;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_impedance-lab");

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The models checked: MJCF file and the mesh directory MuJoCo needs (None: the file's own meshdir).
fn models() -> Vec<(PathBuf, Option<PathBuf>)> {
    vec![
        (
            repo("assets/baxter/baxter.xml"),
            Some(repo("../shared/assets/baxter/meshes")),
        ),
        (repo("../shared/assets/menagerie_models/kuka_iiwa_14/iiwa14.xml"), None),
        (repo("../shared/assets/menagerie_models/kinova_gen3/gen3.xml"), None),
        // a tendon (the fingers' split), equality constraints and servos
        (
            repo("../shared/assets/menagerie_models/franka_emika_panda/panda.xml"),
            None,
        ),
        // the Panda and a free-floating cube (nq = 16, nv = 15), through an <include>
        (
            repo("../shared/assets/menagerie_models/franka_emika_panda/mjx_single_cube.xml"),
            None,
        ),
    ]
}

/// Seeded random states (tests/support/states.rs): limited joints inside their range, unit quaternions,
/// velocities within ±2.
fn random_states(sim: &MujocoSim, count: usize, seed: u64) -> Vec<(Vec<f64>, Vec<f64>)> {
    let mut rng = fastrand::Rng::with_seed(seed);
    let joints = sim.joints();
    (0..count)
        .map(|_| support::states::random_state(&joints, sim.nq(), sim.nv(), 2.0, &mut rng))
        .collect()
}

fn numbers(v: &Value) -> Vec<f64> {
    match v {
        Value::Array(items) => items.iter().flat_map(numbers).collect(),
        Value::Number(n) => vec![n.as_f64().expect("a number")],
        other => panic!("not a number: {other}"),
    }
}

/// max |ours − theirs| / max(max |theirs|, 1e-300).
fn rel_err(ours: &[f64], theirs: &[f64]) -> f64 {
    assert_eq!(ours.len(), theirs.len());
    let scale = theirs.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1e-300);
    ours.iter().zip(theirs).fold(0.0f64, |a, (x, y)| a.max((x - y).abs())) / scale
}

fn abs_err(ours: &[f64], theirs: &[f64]) -> f64 {
    assert_eq!(ours.len(), theirs.len());
    ours.iter().zip(theirs).fold(0.0f64, |a, (x, y)| a.max((x - y).abs()))
}

#[test]
fn inspect_prints_mujocos_numbers_at_every_state() {
    let dir = tempfile::tempdir().expect("temp dir");
    for (xml, meshes) in models() {
        let mut sim = MujocoSim::load(&xml, meshes.as_deref()).expect("MuJoCo loads the model");
        let states = random_states(&sim, 200, 11);
        let json: Vec<Value> = states
            .iter()
            .map(|(q, v)| serde_json::json!({"qpos": q, "qvel": v}))
            .collect();
        let file = dir.path().join("states.json");
        std::fs::write(&file, serde_json::json!({ "states": json }).to_string()).expect("write states");
        let out = Command::new(BIN)
            .arg("inspect")
            .arg(&xml)
            .arg("--state")
            .arg(&file)
            .arg("--json")
            .output()
            .expect("run impedance-lab");
        assert!(
            out.status.success(),
            "{}: {}",
            xml.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let report: Value = serde_json::from_slice(&out.stdout).expect("stdout is one JSON object");

        let (nq, nv) = (sim.nq(), sim.nv());
        assert_eq!(report["nq"], nq);
        assert_eq!(report["nv"], nv);
        let joints = report["joints"].as_array().expect("joints");
        for (ours, theirs) in joints.iter().zip(sim.joints()) {
            assert_eq!(ours["name"], theirs.name.as_str());
            let kind = ["free", "ball", "slide", "hinge"][theirs.kind as usize];
            assert_eq!(ours["type"], kind);
            assert_eq!(ours["qpos_adr"], theirs.qpos_adr);
            assert_eq!(ours["dof_adr"], theirs.dof_adr);
        }
        let bodies = report["bodies"].as_array().expect("bodies");
        assert_eq!(bodies.len(), sim.model_nbody());
        for (b, name) in bodies.iter().enumerate().skip(1) {
            assert_eq!(name.as_str(), sim.body_name(b).as_deref(), "body {b}");
        }
        assert_eq!(report["tendons"].as_array().expect("tendons").len(), sim.ntendon());
        let sites = report["sites"].as_array().expect("sites");
        assert_eq!(sites.len(), sim.nsite());
        for (s, name) in sites.iter().enumerate() {
            assert_eq!(name.as_str(), sim.site_name(s).as_deref(), "site {s}");
        }

        let printed = report["states"].as_array().expect("states");
        assert_eq!(printed.len(), states.len());
        let (mut worst_rel, mut worst_pos) = (0.0f64, 0.0f64);
        let mut m_theirs = vec![0.0; nv * nv];
        for ((q, v), st) in states.iter().zip(printed) {
            sim.set_state(0.0, q, v);
            sim.mass_matrix(&mut m_theirs);
            let m_ours = numbers(&st["M"]);
            worst_rel = worst_rel
                .max(rel_err(&m_ours, &m_theirs))
                .max(rel_err(&numbers(&st["qfrc_bias"]), sim.bias()))
                .max(rel_err(&numbers(&st["qfrc_passive"]), sim.passive()));
            let xpos: Vec<f64> = (0..sim.model_nbody()).flat_map(|b| sim.body_pose(b).0).collect();
            let site_xpos: Vec<f64> = (0..sim.nsite()).flat_map(|s| sim.site_pose(s).0).collect();
            worst_pos = worst_pos
                .max(abs_err(&numbers(&st["xpos"]), &xpos))
                .max(abs_err(&numbers(&st["site_xpos"]), &site_xpos))
                .max(abs_err(&numbers(&st["ten_length"]), sim.ten_length()));
        }
        eprintln!(
            "{}: 200 states, worst relative error of M/bias/passive {worst_rel:.2e}, of positions {worst_pos:.2e} m",
            xml.display()
        );
        assert!(worst_rel <= 1e-10, "{}: relative error {worst_rel:e}", xml.display());
        assert!(worst_pos <= 1e-12, "{}: position error {worst_pos:e} m", xml.display());
    }
}

#[test]
fn without_states_inspect_prints_qpos0_at_rest() {
    let (xml, meshes) = &models()[1];
    let sim = MujocoSim::load(xml, meshes.as_deref()).expect("MuJoCo loads the model");
    let out = Command::new(BIN)
        .args(["inspect", "--json"])
        .arg(xml)
        .output()
        .expect("run impedance-lab");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let states = report["states"].as_array().expect("states");
    assert_eq!(states.len(), 1);
    // MuJoCo's data after loading is qpos0 at rest with mj_forward run
    assert!(rel_err(&numbers(&states[0]["qfrc_bias"]), sim.bias()) <= 1e-10);
    let mut m = vec![0.0; sim.nv() * sim.nv()];
    sim.mass_matrix(&mut m);
    assert!(rel_err(&numbers(&states[0]["M"]), &m) <= 1e-10);
}

#[test]
fn a_bad_states_file_is_refused_naming_the_file_and_field() {
    let dir = tempfile::tempdir().expect("temp dir");
    let xml = repo("../shared/assets/menagerie_models/kuka_iiwa_14/iiwa14.xml");
    let cases = [
        (
            r#"{"states": [{"qpos": [0, 0], "qvel": [0, 0, 0, 0, 0, 0, 0]}]}"#,
            "states[0].qpos: 2 numbers, the model's nq is 7",
        ),
        (
            r#"{"states": [{"qpos": [0, 0, 0, 0, 0, 0, 0], "qvel": [0, 0, 0, 0, 0, 0, true]}]}"#,
            "states[0].qvel[6]: invalid type: boolean",
        ),
        (
            r#"{"states": [{"qpos": [0, 0, 0, 0, 0, 0, 0], "qvel": [0, 0, 0, 0, 0, 0, 1e999]}]}"#,
            "number out of range",
        ),
        (r#"{"states": []}"#, "the file holds no states"),
        (r#"{"states": [{"qpos": []"#, "EOF while parsing"),
    ];
    for (k, (text, want)) in cases.iter().enumerate() {
        let file = dir.path().join(format!("bad{k}.json"));
        std::fs::write(&file, text).expect("write");
        let out = Command::new(BIN)
            .arg("inspect")
            .arg(&xml)
            .arg("--state")
            .arg(&file)
            .env_remove("RUST_BACKTRACE")
            .output()
            .expect("run impedance-lab");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "case {k}: {err}");
        assert!(
            err.contains(&format!("bad{k}.json")) && err.contains(want),
            "case {k}: {err}"
        );
        assert!(out.stdout.is_empty(), "case {k}: nothing on stdout");
    }
}

/// For a scene with contacts and sensors (tests/data/sensors/sensors.xml), each state's `contacts` (geom names,
/// `dist`, `pos`, `frame` ≤ 1e-12; `mj_contactForce` ≤ 1e-10 relative), `efc_force` and `qfrc_constraint`
/// (≤ 1e-8 relative, MuJoCo's solver at tolerance 1e-15), `sensordata` and `cfrc_ext` (≤ 1e-10 relative) are
/// MuJoCo's; the sensors are listed with MuJoCo's addresses, those this engine does not compute as null.
#[test]
fn inspect_prints_contacts_constraint_forces_and_sensors() {
    let dir = tempfile::tempdir().expect("temp dir");
    let xml = repo("tests/data/sensors/sensors.xml");
    let mut sim = MujocoSim::load(&xml, None).expect("MuJoCo loads the scene");
    sim.set_solver_tolerance(1e-15, 1000);
    sim.set_ctrl(&vec![0.0; sim.nu()]);
    let mut rng = fastrand::Rng::with_seed(5);
    let joints = sim.joints();
    let states: Vec<(Vec<f64>, Vec<f64>)> = (0..60)
        .map(|_| {
            let (mut q, v) = support::states::random_state(&joints, sim.nq(), sim.nv(), 1.0, &mut rng);
            // the free bodies near the floor, where they touch it
            for (k, j) in joints.iter().filter(|j| j.kind == 0).enumerate() {
                let a = j.qpos_adr;
                q[a] = [0.3, 0.0][k] + 0.2 * (rng.f64() - 0.5);
                q[a + 1] = [0.3, 0.0][k] + 0.2 * (rng.f64() - 0.5);
                q[a + 2] = -0.02 + 0.15 * rng.f64();
            }
            (q, v)
        })
        .collect();
    let json: Vec<Value> = states
        .iter()
        .map(|(q, v)| serde_json::json!({"qpos": q, "qvel": v}))
        .collect();
    let file = dir.path().join("states.json");
    std::fs::write(&file, serde_json::json!({ "states": json }).to_string()).expect("write states");
    let out = Command::new(BIN)
        .arg("inspect")
        .arg(&xml)
        .arg("--state")
        .arg(&file)
        .arg("--json")
        .output()
        .expect("run impedance-lab");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: Value = serde_json::from_slice(&out.stdout).expect("stdout is one JSON object");

    let sensors = report["sensors"].as_array().expect("sensors");
    assert_eq!(sensors.len(), sim.nsensor());
    for (i, s) in sensors.iter().enumerate() {
        assert_eq!(s["adr"], sim.sensor_adr()[i], "sensor {i}");
        assert_eq!(s["dim"], sim.sensor_dim()[i], "sensor {i}");
    }
    let not_computed: Vec<&Value> = sensors.iter().filter(|s| s["computed"] == false).collect();
    let types: Vec<&str> = not_computed.iter().map(|s| s["type"].as_str().unwrap()).collect();
    assert_eq!(types, ["distance", "rangefinder", "user"]);

    let (mut contacts, mut worst_geom, mut worst_force, mut worst_efc) = (0usize, 0.0f64, 0.0f64, 0.0f64);
    for (k, ((q, v), st)) in states
        .iter()
        .zip(report["states"].as_array().expect("states"))
        .enumerate()
    {
        sim.set_state(0.0, q, v);
        let reference = sim.contacts();
        let printed = st["contacts"].as_array().expect("contacts");
        assert_eq!(printed.len(), reference.len(), "state {k}: contacts");
        contacts += printed.len();
        for (i, (c, r)) in printed.iter().zip(&reference).enumerate() {
            assert_eq!(
                c["geom1"].as_str(),
                sim.geom_name(r.geom[0]).as_deref(),
                "state {k} contact {i}"
            );
            assert_eq!(
                c["geom2"].as_str(),
                sim.geom_name(r.geom[1]).as_deref(),
                "state {k} contact {i}"
            );
            let geometry: Vec<f64> = [numbers(&c["dist"]), numbers(&c["pos"]), numbers(&c["frame"])].concat();
            let theirs: Vec<f64> = [vec![r.dist], r.pos.to_vec(), r.frame.to_vec()].concat();
            worst_geom = worst_geom.max(abs_err(&geometry, &theirs));
            let f = sim.contact_force(i);
            worst_force =
                worst_force.max(abs_err(&numbers(&c["force"]), &f) / f.iter().fold(1.0f64, |a, x| a.max(x.abs())));
        }
        for (what, theirs) in [
            ("efc_force", sim.efc_force()),
            ("qfrc_constraint", sim.qfrc_constraint()),
        ] {
            let ours = numbers(&st[what]);
            let scale = theirs.iter().fold(1.0f64, |a, x| a.max(x.abs()));
            worst_efc = worst_efc.max(abs_err(&ours, theirs) / scale);
        }
        let data = st["sensordata"].as_array().expect("sensordata");
        let theirs = sim.sensordata();
        assert_eq!(data.len(), theirs.len());
        for s in sensors {
            let (adr, dim) = (s["adr"].as_u64().unwrap() as usize, s["dim"].as_u64().unwrap() as usize);
            if s["computed"] == false {
                assert!(data[adr..adr + dim].iter().all(Value::is_null), "state {k}: {s}");
                continue;
            }
            let ours: Vec<f64> = data[adr..adr + dim].iter().flat_map(numbers).collect();
            let r = &theirs[adr..adr + dim];
            let e = abs_err(&ours, r) / r.iter().fold(1.0f64, |a, x| a.max(x.abs()));
            assert!(e <= 1e-10, "state {k}: sensor {s} differs by {e:e}: {ours:?} vs {r:?}");
        }
        let cfrc = numbers(&st["cfrc_ext"]);
        let theirs = sim.cfrc_ext();
        let e = abs_err(&cfrc, theirs) / theirs.iter().fold(1.0f64, |a, x| a.max(x.abs()));
        assert!(e <= 1e-10, "state {k}: cfrc_ext differs by {e:e}");
    }
    eprintln!(
        "sensors.xml: {contacts} contacts in 60 states, geometry ≤ {worst_geom:.1e}, contact forces ≤ \
         {worst_force:.1e}, efc_force/qfrc_constraint ≤ {worst_efc:.1e}"
    );
    assert!(contacts >= 60, "only {contacts} contacts");
    assert!(worst_geom <= 1e-12, "geometry {worst_geom:e}");
    assert!(worst_force <= 1e-10, "contact forces {worst_force:e}");
    assert!(worst_efc <= 1e-8, "efc_force / qfrc_constraint {worst_efc:e}");
}
