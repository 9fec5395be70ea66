//! A keyframe vector shorter than the model's is completed as MuJoCo 4.0.1 does (qpos from qpos0, a free body's
//! position and unit quaternion included; qvel and ctrl with zeros) and a longer one is refused naming the key.

use super::{LoadOptions, MjcfError, load_str};
use std::path::Path;

/// Two hinges (the second with `ref` 0.25 rad, so its qpos0 is not 0), then a free body at (1, 2, 3) rotated
/// about z (its body quaternion is (0.6, 0, 0, 0.8) after normalising 3 0 0 4), one motor.
fn model_with(keys: &str) -> Result<crate::Model, MjcfError> {
    let xml = format!(
        r#"<mujoco><compiler angle="radian"/><worldbody>
  <body name="a"><joint name="j1"/><geom size=".1"/>
    <body name="b" pos="0 0 .5"><joint name="j2" ref="0.25"/><geom size=".1"/></body></body>
  <body name="box" pos="1 2 3" quat="3 0 0 4"><freejoint/><geom size=".1"/></body>
</worldbody>
<actuator><motor joint="j1"/></actuator>
<keyframe>{keys}</keyframe></mujoco>"#
    );
    load_str(&xml, "key.xml", Path::new("."), &LoadOptions::default()).map(|l| l.model)
}

#[test]
fn a_short_qpos_is_completed_from_qpos0_and_the_free_body_pose() {
    let m = model_with(r#"<key name="bent" qpos="0.5"/>"#).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((m.nq, m.nv, m.nu()), (9, 8, 1));
    let k = &m.keyframes[0];
    assert_eq!(k.name, "bent");
    // j1 as given; j2 its ref; the free joint its body's position and quaternion (w x y z)
    let expected = [0.5, 0.25, 1.0, 2.0, 3.0, 0.6, 0.0, 0.0, 0.8];
    assert_eq!(k.qpos.len(), expected.len());
    for (i, (q, e)) in k.qpos.iter().zip(expected).enumerate() {
        assert!((q - e).abs() <= 1e-12, "qpos[{i}] = {q}, expected {e}");
    }
    // and that is qpos0 past the first number
    assert_eq!(&k.qpos[1..], &m.qpos0()[1..]);
    assert_eq!((k.qvel.clone(), k.ctrl.clone()), (vec![0.0; 8], vec![0.0]));
}

#[test]
fn short_qvel_and_an_empty_qpos_keep_their_defaults() {
    let m = model_with(r#"<key qvel="1 2" qpos=""/>"#).unwrap_or_else(|e| panic!("{e}"));
    let k = &m.keyframes[0];
    assert_eq!(k.qpos, m.qpos0());
    assert_eq!(k.qvel, vec![1.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(k.ctrl, vec![0.0]);
}

#[test]
fn a_full_qpos_is_taken_as_written() {
    let m = model_with(r#"<key qpos="0.1 0.2 4 5 6 1 0 0 0" ctrl="0.7"/>"#).unwrap_or_else(|e| panic!("{e}"));
    let k = &m.keyframes[0];
    assert_eq!(k.qpos, vec![0.1, 0.2, 4.0, 5.0, 6.0, 1.0, 0.0, 0.0, 0.0]);
    assert_eq!(k.ctrl, vec![0.7]);
}

#[test]
fn a_long_vector_is_refused_naming_the_key_and_the_attribute() {
    let ten = "0 0 0 0 0 0 0 0 0 0";
    let e = model_with(&format!(r#"<key name="home" qpos="{ten}"/>"#))
        .map(|_| ())
        .unwrap_err();
    let MjcfError::Invalid { at, message } = &e else {
        panic!("{e}")
    };
    assert_eq!((at.element.as_str(), at.attribute.as_deref()), ("key", Some("qpos")));
    assert_eq!(message, "qpos of key 0 ('home') has 10 numbers, expected at most 9");
    // an unnamed second key, ctrl one too long; the name comes first wherever it is written
    let e = model_with(r#"<key/><key ctrl="1 2"/>"#).map(|_| ()).unwrap_err();
    assert!(
        e.to_string()
            .ends_with("ctrl of key 1 has 2 numbers, expected at most 1"),
        "{e}"
    );
    let e = model_with(r#"<key qvel="0 0 0 0 0 0 0 0 0" name="late"/>"#)
        .map(|_| ())
        .unwrap_err();
    assert!(
        e.to_string()
            .ends_with("qvel of key 0 ('late') has 9 numbers, expected at most 8"),
        "{e}"
    );
    // this engine has no activations or mocap bodies: any number there is too many
    let e = model_with(r#"<key act="0"/>"#).map(|_| ()).unwrap_err();
    assert!(
        e.to_string()
            .ends_with("act of key 0 has 1 numbers, expected at most 0"),
        "{e}"
    );
}
