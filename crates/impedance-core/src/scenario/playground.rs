//! A playground scenario for a model nobody wrote a scenario for (a user's own robot, "Load robot…"): its arms
//! found from the kinematic tree, each under task-space position and orientation impedance at its end effector
//! with joint-space posture impedance and gravity compensation — the target to drag, as the robot presets'
//! `<robot>_playground`.
//!
//! **Arms.** An arm is a chain of the tree that ends where the tree branches: walking down from the world, a body
//! whose subtree moves (holds a hinge or slide joint) through exactly one child continues the chain; a body with
//! two or more moving children (a hand with two fingers, a torso with two arms and a head) or none ends it, and
//! each moving child starts a new chain. A chain with at least [`MIN_ARM_JOINTS`] hinge/slide joints is an arm
//! (a gripper's finger, a head's pan joint are not). A free joint starts a new chain below it (a floating base or
//! a loose object is not an arm's base); a chain through a ball joint is no arm (the controllers drive hinges and
//! slides). The end effector is the first site of the end body, else the body's origin.
//!
//! **Gains** (what a student would start from; the divergence guard stops what a model makes unstable):
//! position K = [`POSITION_STIFFNESS_N_PER_M`]·I with damping ratio 1 for a 1 kg point (B = 2√K), orientation
//! [`ORIENTATION_STIFFNESS_NM_PER_RAD`] with B = 2√k·0.1 (a 0.01 kg·m² rotor), joint posture
//! K = [`POSTURE_STIFFNESS_NM_PER_RAD`] per joint with each joint critically damped for its own diagonal inertia
//! at the start posture, Bᵢ = 2√(K·Mᵢᵢ) (light wrist joints get little damping, as the explicit damping of a
//! 2 ms step requires: Bᵢ·h/Mᵢᵢ = 2h√(K/Mᵢᵢ) stays below 2 for Mᵢᵢ above K·h², 2·10⁻⁵ kg·m² here).
//!
//! **Timestep.** The controller's springs and dampers act explicitly (their torques are computed from the state
//! at the start of the step), so the step must resolve the fastest mode they make: at the start posture, with the
//! arm's joint-space stiffness K = K_q + Jₚᵀ Kₚ Jₚ + J_rᵀ k_θ J_r and damping D likewise (J at the end effector),
//! the largest λ of M⁻¹D and ω² of M⁻¹K ([`fastest_rates`]). The scenario's `timestep` is the model's, or the
//! largest of 1, 2, 5 × 10ᵏ s below min(1/λ, 1/ω) where the model's step is longer — half the explicit limit
//! (h·λ < 2, h·ω < 2), a margin for the posture changing. Menagerie's iiwa 14 needs that: it has no armature,
//! and its light last link under the orientation damper is unstable at its 2 ms step.

use super::{Scenario, ScenarioError, limits};
use crate::Model;
use crate::model::JointKind;
use std::fmt::Write;

/// Fewest hinge/slide joints a chain needs to count as an arm.
pub const MIN_ARM_JOINTS: usize = 4;
/// The playground's task-space stiffness (N/m).
pub const POSITION_STIFFNESS_N_PER_M: f64 = 300.0;
/// The playground's orientation stiffness (N·m/rad).
pub const ORIENTATION_STIFFNESS_NM_PER_RAD: f64 = 20.0;
/// The playground's joint posture stiffness (N·m/rad or N/m).
pub const POSTURE_STIFFNESS_NM_PER_RAD: f64 = 1.0;

/// Why a model gets no playground.
#[derive(Debug, thiserror::Error)]
pub enum PlaygroundError {
    #[error(
        "{model}: no arm found (an arm is a chain of at least {MIN_ARM_JOINTS} hinge or slide joints up to where the tree branches)"
    )]
    NoArm { model: String },
    #[error("{model}: the generated scenario does not load: {source}")]
    Scenario {
        model: String,
        #[source]
        source: Box<ScenarioError>,
    },
}

/// One arm found in the tree: its joints (root first) and where it ends.
#[derive(Debug, Clone, PartialEq)]
pub struct FoundArm {
    pub name: String,
    pub joints: Vec<usize>,
    pub end_body: usize,
    /// The end body's first site, if it has one.
    pub site: Option<usize>,
}

/// The arms of `model` as the module doc defines them, in tree order, at most [`limits::MAX_ARMS`].
pub fn find_arms(model: &Model) -> Vec<FoundArm> {
    let nbody = model.bodies.len();
    let mut children = vec![Vec::new(); nbody];
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        children[body.parent].push(b);
    }
    // whether a body's subtree holds a hinge or slide joint (bodies come after their parents)
    let mut moves = vec![false; nbody];
    for b in (1..nbody).rev() {
        let own = model.bodies[b]
            .joints
            .clone()
            .any(|j| matches!(model.joints[j].kind, JointKind::Hinge | JointKind::Slide));
        moves[b] |= own;
        let parent = model.bodies[b].parent;
        if moves[b] && parent != b {
            moves[parent] = true;
        }
    }
    let mut arms = Vec::new();
    // (body, the chain's joints so far, whether the chain went through a ball joint)
    let mut stack: Vec<(usize, Vec<usize>, bool)> = children[0].iter().rev().map(|&c| (c, Vec::new(), false)).collect();
    while let Some((b, mut chain, mut ball)) = stack.pop() {
        for j in model.bodies[b].joints.clone() {
            match model.joints[j].kind {
                JointKind::Hinge | JointKind::Slide => chain.push(j),
                JointKind::Free => {
                    chain.clear();
                    ball = false;
                }
                JointKind::Ball => ball = true,
            }
        }
        let moving: Vec<usize> = children[b].iter().copied().filter(|&c| moves[c]).collect();
        if moving.len() == 1 {
            stack.push((moving[0], chain, ball));
            continue;
        }
        if !ball && chain.len() >= MIN_ARM_JOINTS && arms.len() < limits::MAX_ARMS {
            let site = model.sites.iter().position(|s| s.body == b);
            arms.push(FoundArm {
                name: String::new(),
                joints: chain,
                end_body: b,
                site,
            });
        }
        for &c in moving.iter().rev() {
            stack.push((c, Vec::new(), false));
        }
    }
    name_arms(model, &mut arms);
    arms
}

/// Names the arms: the common prefix of each arm's joint names when the arms' prefixes differ (`left/waist` …
/// → `left`, Baxter's `right_s0` … → `right`), else `arm` (one arm) or `arm1`, `arm2`, …; only the characters a
/// scenario's arm name may have.
fn name_arms(model: &Model, arms: &mut [FoundArm]) {
    let prefixes: Vec<String> = arms
        .iter()
        .map(|a| {
            let names: Vec<&str> = a.joints.iter().map(|&j| model.joints[j].name.as_str()).collect();
            let first = names.first().copied().unwrap_or("");
            let mut n = first.len();
            for other in &names[1..] {
                n = n.min(first.bytes().zip(other.bytes()).take_while(|(x, y)| x == y).count());
            }
            let cleaned: String = first[..n]
                .chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                        c
                    } else {
                        '_'
                    }
                })
                .collect();
            cleaned
                .trim_matches(|c| c == '_' || c == '-')
                .chars()
                .take(limits::MAX_ARM_NAME_CHARS)
                .collect()
        })
        .collect();
    let distinct = prefixes.iter().all(|p| !p.is_empty())
        && prefixes
            .iter()
            .enumerate()
            .all(|(i, p)| prefixes[..i].iter().all(|q| q != p));
    let several = arms.len() > 1;
    for (i, arm) in arms.iter_mut().enumerate() {
        arm.name = if distinct && several {
            prefixes[i].clone()
        } else if several {
            format!("arm{}", i + 1)
        } else {
            "arm".into()
        };
    }
}

/// TOML for a string (a basic string with `"` and `\` escaped, control characters written as `\u`).
fn quoted(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The playground scenario's text for `model` (named `label` in it): the module doc's arms and gains, starting
/// from the model's first keyframe if it has a named one, else its reference posture. Editable TOML, so the user
/// can save and change it.
pub fn playground_toml(model: &Model, label: &str) -> Result<String, PlaygroundError> {
    let arms = find_arms(model);
    if arms.is_empty() {
        return Err(PlaygroundError::NoArm { model: label.into() });
    }
    let keyframe = model.keyframes.iter().find(|k| !k.name.is_empty());
    // the diagonal of M at the start posture, for the posture term's per-joint damping
    let mut data = crate::dynamics::Data::new(model);
    if let Some(k) = keyframe.filter(|k| k.qpos.len() == data.qpos.len()) {
        data.qpos.copy_from_slice(&k.qpos);
    }
    crate::dynamics::forward_kinematics(model, &mut data);
    crate::dynamics::crba(model, &mut data);
    let gravity = model.opt.gravity_m_per_s2.norm() > 0.0;
    // per arm: the posture term's per-joint damping, and the fastest rates its terms make
    let mut damping_of = Vec::with_capacity(arms.len());
    let mut timestep_s = model.opt.timestep_s;
    for arm in &arms {
        let dofs: Vec<usize> = arm.joints.iter().map(|&j| model.joints[j].dof).collect();
        let b_q: Vec<f64> = dofs
            .iter()
            .map(|&d| 2.0 * (POSTURE_STIFFNESS_NM_PER_RAD * data.mass_entry(d, d).max(1e-6)).sqrt())
            .collect();
        let (lambda, omega) = fastest_rates(model, &data, arm, &b_q);
        let limit = 1.0 / lambda.max(omega);
        if limit < timestep_s {
            timestep_s = nice_below(limit);
        }
        damping_of.push(b_q);
    }
    let name: String = label
        .chars()
        .filter(|c| !c.is_control())
        .take(limits::MAX_NAME_CHARS - 11)
        .collect();
    let mut t = String::new();
    let _ = writeln!(
        t,
        "# Impedance Lab scenario generated for {} (impedance_core::scenario::playground): each arm found in its tree",
        quoted(&name)
    );
    let _ = writeln!(
        t,
        "# under position + orientation impedance at its end effector, joint posture impedance (each joint"
    );
    let _ = writeln!(
        t,
        "# critically damped for its own inertia){}.",
        if gravity { " and gravity compensation" } else { "" }
    );
    let _ = writeln!(t, "name = {}", quoted(&format!("{name}_playground")));
    let arm_list: Vec<String> = arms
        .iter()
        .map(|a| format!("{} ({} joints)", a.name, a.joints.len()))
        .collect();
    let _ = writeln!(
        t,
        "description = {}",
        quoted(&format!(
            "playground for {name}: {}; position K = {} N/m, orientation k = {} N·m/rad, posture K = {} N·m/rad; drag the target",
            arm_list.join(", "),
            POSITION_STIFFNESS_N_PER_M,
            ORIENTATION_STIFFNESS_NM_PER_RAD,
            POSTURE_STIFFNESS_NM_PER_RAD
        ))
    );
    let _ = writeln!(t, "model = {}", quoted(&name));
    let _ = writeln!(t, "duration = 60.0\nsample_interval = 0.01");
    if let Some(k) = keyframe {
        let _ = writeln!(t, "keyframe = {}", quoted(&k.name));
    }
    if timestep_s < model.opt.timestep_s {
        let _ = writeln!(
            t,
            "# the model's {} s step does not resolve the controller's fastest mode at the start posture",
            model.opt.timestep_s
        );
        let _ = writeln!(t, "timestep = {timestep_s:?}");
    }
    for (arm, b_q) in arms.iter().zip(&damping_of) {
        let joints: Vec<String> = arm.joints.iter().map(|&j| quoted(&model.joints[j].name)).collect();
        let _ = writeln!(t, "\n[arms.{}]\njoints = [{}]", arm.name, joints.join(", "));
        match arm.site {
            Some(s) => {
                let _ = writeln!(t, "site = {}", quoted(&model.sites[s].name));
            }
            None => {
                let _ = writeln!(
                    t,
                    "body = {}\npoint = [0.0, 0.0, 0.0]",
                    quoted(&model.bodies[arm.end_body].name)
                );
            }
        }
        if gravity {
            let _ = writeln!(t, "\n[[arms.{}.terms]]\nkind = \"gravity\"", arm.name);
        }
        let k = POSITION_STIFFNESS_N_PER_M;
        let _ = writeln!(
            t,
            "\n[[arms.{}.terms]]\nkind = \"position\"\nstiffness = {k:?}\ndamping = {:?}\ntarget = {{ kind = \"initial\" }}",
            arm.name,
            2.0 * k.sqrt()
        );
        let k = ORIENTATION_STIFFNESS_NM_PER_RAD;
        let _ = writeln!(
            t,
            "\n[[arms.{}.terms]]\nkind = \"orientation\"\nstiffness = {k:?}\ndamping = {:?}\ntarget = {{ kind = \"initial\" }}",
            arm.name,
            2.0 * (k * 0.01).sqrt()
        );
        let k = POSTURE_STIFFNESS_NM_PER_RAD;
        let damping: Vec<String> = b_q.iter().map(|b| format!("{b:.6}")).collect();
        let _ = writeln!(
            t,
            "\n[[arms.{}.terms]]\nkind = \"joint\"\nstiffness = {k:?}\ndamping = [{}]\ntarget = {{ kind = \"initial\" }}",
            arm.name,
            damping.join(", ")
        );
    }
    Ok(t)
}

/// The playground's largest damping rate λ (1/s, of M⁻¹D) and stiffness frequency ω (rad/s, √ of M⁻¹K's largest
/// eigenvalue) on `arm`'s joints at `data`'s posture (see the module doc), from the generalised symmetric
/// eigenproblems through M's Cholesky factor L: eig(L⁻¹ D L⁻ᵀ). The arm's block of M is read from `data`'s packed
/// M ([`crate::dynamics::Data::mass_entry`], after `crba`): no dense nv×nv matrix.
pub fn fastest_rates(model: &Model, data: &crate::dynamics::Data, arm: &FoundArm, b_q: &[f64]) -> (f64, f64) {
    use nalgebra::DMatrix;
    let nv = model.nv;
    let dofs: Vec<usize> = arm.joints.iter().map(|&j| model.joints[j].dof).collect();
    let n = dofs.len();
    let (mut jacp, mut jacr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
    match arm.site {
        Some(s) => crate::dynamics::jacobian_site(model, data, s, &mut jacp, &mut jacr),
        None => crate::dynamics::jacobian_body(model, data, arm.end_body, &mut jacp, &mut jacr),
    }
    let jp = DMatrix::from_fn(3, n, |r, c| jacp[r * nv + dofs[c]]);
    let jr = DMatrix::from_fn(3, n, |r, c| jacr[r * nv + dofs[c]]);
    let m = DMatrix::from_fn(n, n, |r, c| data.mass_entry(dofs[r], dofs[c]));
    let (kp, ko) = (POSITION_STIFFNESS_N_PER_M, ORIENTATION_STIFFNESS_NM_PER_RAD);
    let (bp, bo) = (2.0 * kp.sqrt(), 2.0 * (ko * 0.01).sqrt());
    let task = |kp: f64, ko: f64| jp.transpose() * &jp * kp + jr.transpose() * &jr * ko;
    let k = task(kp, ko) + DMatrix::identity(n, n) * POSTURE_STIFFNESS_NM_PER_RAD;
    let d = task(bp, bo) + DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(b_q));
    let Some(chol) = m.cholesky() else {
        return (f64::INFINITY, f64::INFINITY);
    };
    let l = chol.l();
    let largest = |a: &DMatrix<f64>| -> f64 {
        // L⁻¹ A L⁻ᵀ: two triangular solves
        let Some(x) = l.solve_lower_triangular(a) else {
            return f64::INFINITY;
        };
        let Some(y) = l.solve_lower_triangular(&x.transpose()) else {
            return f64::INFINITY;
        };
        let y = (&y + y.transpose()) * 0.5;
        y.symmetric_eigenvalues().iter().copied().fold(0.0, f64::max)
    };
    (largest(&d), largest(&k).sqrt())
}

/// The largest of 1, 2, 5 × 10ᵏ s not above `limit_s` (at least 1 µs).
fn nice_below(limit_s: f64) -> f64 {
    let mut best = 1e-6;
    for exp in -6..=0 {
        for m in [1.0, 2.0, 5.0] {
            let h = m * 10f64.powi(exp);
            if h <= limit_s {
                best = h;
            }
        }
    }
    best
}

/// [`playground_toml`], parsed.
pub fn playground_for(model: &Model, label: &str) -> Result<Scenario, PlaygroundError> {
    let text = playground_toml(model, label)?;
    Scenario::from_toml(&text, &format!("{label} (generated playground)")).map_err(|e| PlaygroundError::Scenario {
        model: label.into(),
        source: Box::new(e),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mjcf::{LoadOptions, load_str};
    use std::path::Path;

    fn load(xml: &str) -> Model {
        load_str(xml, "t.xml", Path::new("."), &LoadOptions::default())
            .unwrap()
            .model
    }

    /// A link with a hinge about `axis`, `inner` inside it.
    fn link(name: &str, axis: &str, inner: &str) -> String {
        format!(
            r#"<body name="{name}" pos="0 0 0.2"><joint name="{name}_j" axis="{axis}"/>
               <geom type="capsule" size="0.03" fromto="0 0 0 0 0 0.2" mass="1"/>{inner}</body>"#
        )
    }

    fn chain(prefix: &str, n: usize, end: &str) -> String {
        let mut inner = end.to_string();
        for i in (0..n).rev() {
            inner = link(
                &format!("{prefix}{i}"),
                if i % 2 == 0 { "0 0 1" } else { "0 1 0" },
                &inner,
            );
        }
        inner
    }

    #[test]
    fn a_two_fingered_hand_ends_the_arm_and_fingers_are_not_arms() {
        let fingers = r#"<body name="hand"><site name="tcp" pos="0 0 0.1"/>
            <body name="f1"><joint name="f1" type="slide" axis="1 0 0"/><geom size="0.01" mass="0.1"/></body>
            <body name="f2"><joint name="f2" type="slide" axis="-1 0 0"/><geom size="0.01" mass="0.1"/></body></body>"#;
        let xml = format!("<mujoco><worldbody>{}</worldbody></mujoco>", chain("link", 6, fingers));
        let model = load(&xml);
        let arms = find_arms(&model);
        assert_eq!(arms.len(), 1);
        assert_eq!(arms[0].name, "arm");
        assert_eq!(arms[0].joints, (0..6).collect::<Vec<_>>());
        assert_eq!(model.bodies[arms[0].end_body].name, "hand");
        assert_eq!(arms[0].site.map(|s| model.sites[s].name.as_str()), Some("tcp"));
        let scenario = playground_for(&model, "two fingers").unwrap();
        assert_eq!(scenario.arms.len(), 1);
        assert_eq!(
            scenario.arms["arm"].terms.len(),
            4,
            "gravity, position, orientation, joint"
        );
    }

    #[test]
    fn two_arms_on_a_torso_are_named_by_their_joints_and_a_head_is_not_an_arm() {
        let head = r#"<body name="head"><joint name="head_pan"/><geom size="0.05" mass="1"/></body>"#;
        let torso = format!(
            r#"<body name="torso"><geom size="0.1" mass="10"/>{head}{}{}</body>"#,
            chain("left_", 5, ""),
            chain("right_", 7, "")
        );
        let model = load(&format!("<mujoco><worldbody>{torso}</worldbody></mujoco>"));
        let arms = find_arms(&model);
        let names: Vec<&str> = arms.iter().map(|a| a.name.as_str()).collect();
        assert_eq!(names, ["left", "right"]);
        assert_eq!(arms[0].joints.len(), 5);
        assert_eq!(arms[1].joints.len(), 7);
        // no site there: the end body's origin
        assert!(arms[1].site.is_none());
        let text = playground_toml(&model, "torso \"bot\"").unwrap();
        let scenario = Scenario::from_toml(&text, "gen").unwrap();
        assert_eq!(scenario.name, "torso \"bot\"_playground");
        assert!(text.contains("body = \"right_6\""), "{text}");
    }

    #[test]
    fn posture_damping_is_critical_for_each_joints_own_inertia() {
        let model = load(&format!(
            "<mujoco><worldbody>{}</worldbody></mujoco>",
            chain("l", 4, "")
        ));
        let scenario = playground_for(&model, "four").unwrap();
        let super::super::TermSpec::Joint { damping, .. } = &scenario.arms["arm"].terms[3] else {
            panic!("the fourth term is the joint term")
        };
        let super::super::Gain::Diagonal(b) = damping else {
            panic!("per-joint damping")
        };
        let mut data = crate::dynamics::Data::new(&model);
        crate::dynamics::forward_kinematics(&model, &mut data);
        crate::dynamics::crba(&model, &mut data);
        let mut m = vec![0.0; 16];
        data.mass_matrix(&mut m);
        for i in 0..4 {
            let expected = 2.0 * (POSTURE_STIFFNESS_NM_PER_RAD * m[i * 4 + i]).sqrt();
            assert!((b[i] - expected).abs() <= 1e-6, "joint {i}: {} vs {expected}", b[i]);
        }
        // the inner pitch joint carries more of the chain than the outer one: more inertia, more damping
        assert!(b[1] > 2.0 * b[3], "{b:?}");
    }

    #[test]
    fn a_model_without_an_arm_says_so_and_a_free_body_starts_no_arm_of_its_base() {
        let xml = format!(
            r#"<mujoco><worldbody><body name="box"><freejoint/><geom size="0.1" mass="1"/>{}</body>
               <body name="short">{}</body></worldbody></mujoco>"#,
            chain("a", 4, ""),
            chain("b", 3, "")
        );
        let model = load(&xml);
        let arms = find_arms(&model);
        assert_eq!(
            arms.len(),
            1,
            "the 4-joint chain on the free body; the 3-joint one is too short"
        );
        assert_eq!(arms[0].joints.len(), 4);
        let none = load(&format!(
            "<mujoco><worldbody>{}</worldbody></mujoco>",
            chain("b", 3, "")
        ));
        let e = playground_for(&none, "short.xml").unwrap_err();
        assert!(e.to_string().contains("short.xml: no arm found"), "{e}");
    }
}
