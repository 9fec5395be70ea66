//! A keyframe shorter than the model — the usual way to put an object in front of a Menagerie robot whose file
//! has a `<key>` — loads, with the rest of the key filled from qpos0 exactly as MuJoCo 4.0.1 fills `key_qpos`.
#![cfg(feature = "mujoco")]

use impedance_lab::mujoco::MujocoSim;
use std::path::Path;

const IIWA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../shared/assets/menagerie_models/kuka_iiwa_14"
);

/// Copies of the robot folder's files into `dir` (MuJoCo resolves `meshdir` against the main file's folder).
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let dest = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_dir(&path, &dest);
        } else {
            std::fs::copy(&path, &dest).unwrap();
        }
    }
}

#[test]
fn a_free_box_beside_a_keyframed_robot_fills_the_key_from_qpos0_as_mujoco() {
    let dir = tempfile::tempdir().unwrap();
    copy_dir(Path::new(IIWA), dir.path());
    let xml = dir.path().join("scene_with_box.xml");
    std::fs::write(
        &xml,
        r#"<mujoco model="iiwa14 with a box">
  <include file="scene.xml"/>
  <worldbody>
    <body name="box" pos="0.6 -0.1 0.05" quat="0.8 0 0 0.6">
      <freejoint/>
      <geom type="box" size="0.03 0.03 0.03" mass="0.2"/>
    </body>
  </worldbody>
</mujoco>"#,
    )
    .unwrap();
    let ours = impedance_lab::mjcf::load_file(&xml, &Default::default())
        .unwrap_or_else(|e| panic!("our loader: {e}"))
        .model;
    assert_eq!(ours.nq, 7 + 7, "seven hinges and a free joint");
    let key = &ours.keyframes[0];
    assert_eq!(key.name, "home");
    let mj = MujocoSim::load(&xml, None).unwrap_or_else(|e| panic!("MuJoCo: {e}"));
    let theirs = mj.first_key_qpos().expect("MuJoCo has the key");
    assert_eq!(key.qpos.len(), theirs.len());
    for (i, (a, b)) in key.qpos.iter().zip(&theirs).enumerate() {
        assert!((a - b).abs() <= 1e-15, "key_qpos[{i}]: ours {a}, MuJoCo {b}");
    }
    // the key's own numbers, then the box at its body pose (qpos0)
    assert_eq!(key.qpos[3], "-1.5708".parse::<f64>().unwrap());
    assert_eq!(&key.qpos[7..10], &[0.6, -0.1, 0.05]);
    // the body's quaternion, normalised (to 1e-15)
    for (k, q) in [(10, 0.8), (11, 0.0), (12, 0.0), (13, 0.6)] {
        assert!((key.qpos[k] - q).abs() <= 1e-15, "qpos[{k}] = {}", key.qpos[k]);
    }
}
