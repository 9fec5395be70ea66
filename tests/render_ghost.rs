//! A ghost (a second run of the same model) is drawn translucent over the scene: where it stands apart from the
//! robot it tints the picture pale blue, where it coincides with the robot it vanishes (depth-tested, no depth
//! writes), a diverged ghost is hidden, and hiding it restores the picture exactly.

mod support;

use impedance_lab::dynamics::forward_kinematics;
use impedance_lab::render::{Frame, OrbitCamera};
use impedance_lab::simulation::Simulation;

const SIZE: (u32, u32) = (480, 270);

/// Pixels whose colour differs by more than `levels` (0–255) in some channel.
fn changed(a: &Frame, b: &Frame, levels: u8) -> usize {
    a.rgba
        .chunks(4)
        .zip(b.rgba.chunks(4))
        .filter(|(p, q)| p.iter().zip(q.iter()).any(|(x, y)| x.abs_diff(*y) > levels))
        .count()
}

/// Pixels where `b` is bluer than `a` (blue gained more than red) by at least `levels`.
fn bluer(a: &Frame, b: &Frame, levels: i32) -> usize {
    a.rgba
        .chunks(4)
        .zip(b.rgba.chunks(4))
        .filter(|(p, q)| (q[2] as i32 - p[2] as i32) - (q[0] as i32 - p[0] as i32) >= levels)
        .count()
}

#[test]
fn a_ghost_apart_from_the_robot_tints_it_blue_a_coincident_one_vanishes() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    let mut sim = Simulation::preset("fig3").expect("fig3");
    forward_kinematics(&sim.engine.model, &mut sim.engine.data);
    let model = sim.engine.model.clone();
    let camera = OrbitCamera::default();
    let mut scene = gpu.scene(&model, None).expect("scene");
    let plain = gpu
        .render(&mut scene, &model, &sim.engine.data, &camera, SIZE)
        .expect("frame");

    // the same state as the ghost: it coincides with the robot and adds (almost) nothing
    let same = sim.engine.data.clone();
    scene.update_ghost(&gpu.queue, &model, Some(&same));
    let coincident = gpu
        .render(&mut scene, &model, &sim.engine.data, &camera, SIZE)
        .expect("frame");
    let n_coincident = changed(&plain, &coincident, 24);

    // the right arm swung by 0.6 rad at the shoulder: the ghost stands apart
    let mut apart = sim.clone();
    let s0 = model.joint_id("right_s0").expect("right_s0");
    apart.engine.data.qpos[model.joints[s0].qpos_adr] += 0.6;
    forward_kinematics(&model, &mut apart.engine.data);
    scene.update_ghost(&gpu.queue, &model, Some(&apart.engine.data));
    let with_ghost = gpu
        .render(&mut scene, &model, &sim.engine.data, &camera, SIZE)
        .expect("frame");
    let n_bluer = bluer(&plain, &with_ghost, 20);
    let total = (SIZE.0 * SIZE.1) as usize;
    eprintln!("ghost apart: {n_bluer} bluer pixels; coincident: {n_coincident} changed pixels of {total}");
    // Measured on llvmpipe/lavapipe: the swung arm tints ~1400 pixels (1.1 % of the frame), a coincident ghost
    // changes none (its surfaces fail the depth test against the robot's own); the bounds leave room for MSAA
    // silhouette differences between adapters.
    assert!(n_bluer > total / 400, "the apart ghost tints {n_bluer} pixels blue");
    assert!(
        n_coincident < n_bluer / 10,
        "coincident ghost changes {n_coincident} pixels vs {n_bluer}"
    );

    // a diverged ghost is hidden, and so is `None`: the picture is the plain one again
    let mut diverged = apart.engine.data.clone();
    diverged.geom_xpos[1].x = f64::NAN;
    scene.update_ghost(&gpu.queue, &model, Some(&diverged));
    let hidden = gpu
        .render(&mut scene, &model, &sim.engine.data, &camera, SIZE)
        .expect("frame");
    assert_eq!(changed(&plain, &hidden, 0), 0, "a non-finite ghost draws nothing");
    scene.update_ghost(&gpu.queue, &model, None);
    let off = gpu
        .render(&mut scene, &model, &sim.engine.data, &camera, SIZE)
        .expect("frame");
    assert_eq!(changed(&plain, &off, 0), 0, "no ghost, same picture");
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("render_ghost.png");
    with_ghost.save_png(&out).expect("png");
    eprintln!("ghost frame: {}", out.display());
}
