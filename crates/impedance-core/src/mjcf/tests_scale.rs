//! Loading is linear in the model's size, counted in work (entries visited, names looked up, solves and dense
//! Jacobians by their length:
//! `crate::model::work`), not in seconds: twice the bodies take at most 2.2× the work, for a wide tree and for a
//! forest of deep chains; and models whose dense arrays would pass `MAX_DENSE_ENTRIES` are refused by name.

use super::{LoadOptions, MjcfError, load_str};
use crate::model::{MAX_DENSE_ENTRIES, work};
use std::path::Path;

/// `n` bodies with one hinge each, in chains of `depth` bodies under the world (1: a flat list); each body,
/// joint and site named and each joint driven by a named motor, so that the references by name are loaded too.
fn model_text(n: usize, depth: usize) -> String {
    let mut s = String::from("<mujoco><worldbody>\n");
    let mut open = 0;
    for i in 0..n {
        s.push_str(&format!(
            "<body name=\"b{i}\" pos=\"0 0 .1\"><joint name=\"j{i}\" type=\"hinge\"/><geom size=\".01\"/>\
             <site name=\"s{i}\"/>"
        ));
        open += 1;
        if open == depth {
            s.push_str(&"</body>".repeat(open));
            s.push('\n');
            open = 0;
        }
    }
    s.push_str(&"</body>".repeat(open));
    s.push_str("</worldbody>\n<actuator>\n");
    for i in 0..n {
        s.push_str(&format!("<motor name=\"m{i}\" joint=\"j{i}\"/>\n"));
    }
    s.push_str("</actuator>\n</mujoco>\n");
    s
}

/// The work counted while loading `xml` (which must load).
fn work_of(xml: &str) -> u64 {
    work::reset();
    let loaded = load_str(xml, "scale.xml", Path::new("."), &LoadOptions::default());
    assert!(loaded.is_ok(), "{:?}", loaded.err());
    work::count()
}

/// Work(2n) / Work(n) for chains of `depth`.
fn doubling_ratio(n: usize, depth: usize) -> (u64, u64, f64) {
    let (w1, w2) = (work_of(&model_text(n, depth)), work_of(&model_text(2 * n, depth)));
    (w1, w2, w2 as f64 / w1 as f64)
}

#[test]
fn twice_the_bodies_of_a_wide_tree_take_at_most_2_2_times_the_work() {
    for n in [500, 1000] {
        let (w1, w2, r) = doubling_ratio(n, 1);
        // the work is not nothing: at least one step per body
        assert!(w1 >= n as u64, "{w1}");
        println!("flat {n} → {}: work {w1} → {w2}, ratio {r:.3}", 2 * n);
        assert!(r <= 2.2, "flat {n} → {}: work {w1} → {w2}, ratio {r:.3}", 2 * n);
    }
}

#[test]
fn twice_the_chains_of_depth_50_take_at_most_2_2_times_the_work() {
    // each chain's mass matrix is dense (50·51/2 entries), so the work per body is about the depth; doubling the
    // number of chains doubles it
    let (w1, w2, r) = doubling_ratio(1000, 50);
    assert!(w1 >= 1000 * 50, "{w1}");
    println!("chains of 50, 1000 → 2000 bodies: work {w1} → {w2}, ratio {r:.3}");
    assert!(
        r <= 2.2,
        "chains of 50, 1000 → 2000 bodies: work {w1} → {w2}, ratio {r:.3}"
    );
}

fn load_err(xml: &str) -> MjcfError {
    match load_str(xml, "big.xml", Path::new("."), &LoadOptions::default()) {
        Ok(_) => panic!("loaded a model past the dense-size limit"),
        Err(e) => e,
    }
}

#[test]
fn a_mass_matrix_past_the_limit_is_refused_naming_nm() {
    // 12 chains of 200 bodies with 6 hinges each: 12 · 1200·1201/2 = 8,647,200 packed entries > 2²³
    let body = "<body><joint/><joint/><joint/><joint/><joint/><joint/><geom size=\".01\"/>";
    let chain = format!("{}{}\n", body.repeat(200), "</body>".repeat(200));
    let xml = format!("<mujoco><worldbody>\n{}</worldbody></mujoco>", chain.repeat(12));
    let e = load_err(&xml);
    let MjcfError::Invalid { at, message } = &e else {
        panic!("{e}")
    };
    assert_eq!(
        (at.file.as_str(), at.line, at.element.as_str()),
        ("big.xml", 1, "worldbody")
    );
    assert!(message.starts_with("nM ("), "{message}");
    assert!(
        message.contains("= 8647200 exceeds this engine's limit of 8388608 entries"),
        "{message}"
    );
    assert!(message.contains("nv = 14400"), "{message}");
    assert_eq!(MAX_DENSE_ENTRIES, 8_388_608);
    // 11 such chains (7,926,600 entries) load
    let xml = format!("<mujoco><worldbody>\n{}</worldbody></mujoco>", chain.repeat(11));
    let m = load_str(&xml, "big.xml", Path::new("."), &LoadOptions::default()).map(|l| l.model);
    let m = m.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((m.nv, m.tree.paths.packed_len()), (13_200, 7_926_600));
}

#[test]
fn constraint_rows_past_the_limit_are_refused_naming_them() {
    // 1500 limited hinges: 3000 limit rows; 3000 × 1500 = 4,500,000 Jacobian entries pass, but 3000² = 9,000,000
    // entries of the solver's matrices > 2²³
    let body = "<body><joint range=\"-1 1\"/><geom size=\".01\"/></body>\n";
    let xml = format!("<mujoco><worldbody>\n{}</worldbody></mujoco>", body.repeat(1500));
    let e = load_err(&xml);
    let MjcfError::Invalid { message, .. } = &e else {
        panic!("{e}")
    };
    assert!(
        message.starts_with("constraint rows² (3000 rows) = 9000000 exceeds this engine's limit of 8388608"),
        "{message}"
    );
    assert!(message.contains("nv = 1500, 1501 bodies"), "{message}");
    // 1400 limited hinges (2800² = 7,840,000) load
    let xml = format!("<mujoco><worldbody>\n{}</worldbody></mujoco>", body.repeat(1400));
    assert!(load_str(&xml, "big.xml", Path::new("."), &LoadOptions::default()).is_ok());
}

#[test]
fn a_wide_tree_of_60000_bodies_is_within_the_limits() {
    // the flat list's mass matrix is diagonal: nM = nv, far below the limit (nothing is allocated here)
    let body = "<body><joint/><geom size=\".01\"/></body>";
    let xml = format!("<mujoco><worldbody>{}</worldbody></mujoco>", body.repeat(3));
    let m = load_str(&xml, "w.xml", Path::new("."), &LoadOptions::default()).map(|l| l.model);
    let mut m = m.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(crate::model::DenseSizes::of(&m).nm, 3);
    // 60000 copies of a body, counted without loading them
    let b = m.bodies[1].clone();
    let j = m.joints[0].clone();
    m.bodies.truncate(1);
    m.joints.clear();
    for i in 0..60_000 {
        let mut body = b.clone();
        body.joints = i..i + 1;
        m.bodies.push(body);
        m.joints.push(j.clone());
    }
    m.nv = 60_000;
    let s = crate::model::DenseSizes::of(&m);
    // no constraint rows but the contacts' (the bodies' geoms may collide), kept within the limit
    let contact_rows = crate::collision::driver::contact_capacity(&m) * crate::collision::driver::rows_per_contact(&m);
    assert_eq!((s.nm, s.rows, s.nv), (60_000, contact_rows, 60_000));
    assert!(crate::model::check_dense_sizes(&m).is_ok());
}
