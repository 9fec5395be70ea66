//! Fuzz target: the MJCF loader must return `Ok` or `Err` for any UTF-8 text, never panic; and any bytes as the
//! STL or OBJ file of a moving body's mesh geom (and of a primitive fitted to it) give `Ok` or `Err` too (mesh
//! reading, MuJoCo's mesh inertia and fitting).
#![no_main]

use impedance_lab::mjcf::{LoadOptions, load_str};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = load_str(text, "fuzz.xml", Path::new("."), &LoadOptions::default());
    }
    let dir = std::env::temp_dir().join(format!("impedance-fuzz-mesh-{}", std::process::id()));
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    for ext in ["stl", "obj"] {
        if std::fs::write(dir.join(format!("m.{ext}")), data).is_ok() {
            let xml = format!(
                r#"<mujoco><asset><mesh file="m.{ext}" scale="1 -2 1"/></asset><worldbody><body><joint/>
                <geom type="mesh" mesh="m"/><geom type="capsule" mesh="m"/></body></worldbody></mujoco>"#
            );
            let _ = load_str(&xml, "fuzz.xml", &dir, &LoadOptions::default());
        }
    }
});
