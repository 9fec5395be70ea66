//! `render --ellipsoids` draws each end-effector ellipsoid as its three principal ellipses about the site, its
//! largest semi-axis a fixed ELLIPSOID_LARGEST_PX pixels at any zoom (the values go in a legend, with their
//! units); an ellipsoid that is refused (the commanded one of a term that is off) is not drawn and the legend
//! says why; the drawn frame shows the ellipsoid's colour around the hand.

mod support;

use impedance_lab::analysis::EllipsoidKind;
use impedance_lab::dynamics::{crba, factor_ltdl, forward_kinematics};
use impedance_lab::render::overlay::{
    ELLIPSOID_LARGEST_PX, ELLIPSOID_SEGMENTS, ellipsoid_color, ellipsoid_legend, metres_per_pixel,
};
use impedance_lab::render::{OrbitCamera, OverlayState};
use impedance_lab::simulation::Simulation;

const SIZE: (u32, u32) = (640, 360);

fn settled(preset: &str, t: f64) -> Simulation {
    let mut sim = Simulation::preset(preset).expect("a preset");
    let h = sim.engine.model.opt.timestep_s;
    while sim.time() < t - 0.5 * h {
        sim.step();
    }
    let (model, data) = (&sim.engine.model, &mut sim.engine.data);
    forward_kinematics(model, data);
    crba(model, data);
    factor_ltdl(&data.paths, &data.qm, None, &mut data.qld);
    sim
}

#[test]
fn ellipses_lie_on_the_ellipsoid_and_keep_their_pixel_size_at_any_zoom() {
    let sim = settled("fig4", 0.5);
    let mut view = OverlayState::new(&sim);
    let kinds = [EllipsoidKind::Stiffness, EllipsoidKind::Inertia];
    let plain = view.build(&sim, &OrbitCamera::default(), SIZE.1 as f32).segments.len();
    view.ellipsoids = kinds.to_vec();
    let site = sim.arms[0].controller.arm.site;
    let centre = sim.engine.data.site_xpos[site].cast::<f32>();
    for distance_m in [1.5, 4.0] {
        let cam = OrbitCamera {
            target: centre,
            distance_m,
            ..Default::default()
        };
        let segments = view.build(&sim, &cam, SIZE.1 as f32).segments.clone();
        // three ellipses of ELLIPSOID_SEGMENTS segments per ellipsoid, two kinds, two arms
        assert_eq!(
            segments.len() - plain,
            3 * ELLIPSOID_SEGMENTS * kinds.len() * sim.arms.len()
        );
        let e = view.ellipsoid_readout[0].stiffness.expect("fig4's stiffness ellipsoid");
        let largest_m = f64::from(ELLIPSOID_LARGEST_PX * metres_per_pixel(&cam, &e.centre_world_m, SIZE.1 as f32));
        // the right arm's stiffness ellipses come first after the plain overlays; every vertex of the (a0, a1)
        // ellipse satisfies (x·a0/r0)² + (x·a1/r1)² = 1 (1e-5: f32 vertices of a ~0.1 m figure)
        let r: Vec<f64> = e.semi_axes.iter().map(|s| s / e.semi_axes[0] * largest_m).collect();
        for seg in &segments[plain..plain + ELLIPSOID_SEGMENTS] {
            let x = nalgebra::Vector3::new(seg.a[0] as f64, seg.a[1] as f64, seg.a[2] as f64) - e.centre_world_m;
            let q = (x.dot(&e.axes_world[0]) / r[0]).powi(2) + (x.dot(&e.axes_world[1]) / r[1]).powi(2);
            assert!((q - 1.0).abs() < 1e-4 * (r[0] / r[1]).max(1.0), "q = {q}");
            assert!(x.dot(&e.axes_world[2]).abs() < 1e-5);
        }
        // the tip of the largest axis is ELLIPSOID_LARGEST_PX from the centre on screen (±2 px: the axis is
        // foreshortened by its angle to the screen, so compare the axis's projection bound instead)
        let tip = (e.centre_world_m + e.axes_world[0] * largest_m).cast::<f32>();
        let (c, t) = (cam.project(centre, SIZE).unwrap(), cam.project(tip, SIZE).unwrap());
        let px = ((t.0 - c.0).powi(2) + (t.1 - c.1).powi(2)).sqrt();
        assert!(px <= ELLIPSOID_LARGEST_PX + 2.0, "{px} px at {distance_m} m");
    }
    let legend = ellipsoid_legend(&sim, &view.ellipsoid_readout, &kinds);
    assert_eq!(legend.len(), 4);
    // arms in the scenario's order (left, right), each kind in the order asked
    let first = sim.arms[0].name();
    assert!(
        legend[0].starts_with(&format!("{first} stiffness K_x = (J K_eff⁻¹ Jᵀ)⁻¹ (N/m): ")),
        "{}",
        legend[0]
    );
    assert!(
        legend[1].starts_with(&format!("{first} inertia Λ = (J M⁻¹ Jᵀ)⁻¹ (kg): ")),
        "{}",
        legend[1]
    );
}

#[test]
fn an_undefined_ellipsoid_is_not_drawn_and_the_legend_says_why() {
    let mut sim = settled("fig4", 0.0);
    let mut view = OverlayState::new(&sim);
    view.ellipsoids = vec![EllipsoidKind::CommandedDamping];
    // fig4 has a position term: its commanded damping is drawn (B_p = 10 I: a sphere)
    view.build(&sim, &OrbitCamera::default(), SIZE.1 as f32);
    let e = view.ellipsoid_readout[0].commanded_damping.expect("B_p");
    assert!(e.semi_axes.iter().all(|&s| (s - 10.0).abs() < 1e-12));
    // with the position term off there is none, and the legend says so
    sim.arms[0]
        .controller
        .set_enabled(impedance_lab::control::TermKind::Position, false);
    view.build(&sim, &OrbitCamera::default(), SIZE.1 as f32);
    let legend = ellipsoid_legend(&sim, &view.ellipsoid_readout, &view.ellipsoids);
    assert_eq!(
        legend[0],
        format!(
            "{} commanded damping B_p: not drawn: commanded_damping: the position term is off",
            sim.arms[0].name()
        )
    );
}

#[test]
fn the_frame_shows_the_inertia_ellipsoid_around_the_hand() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    let sim = settled("fig4", 0.5);
    let mut view = OverlayState::new(&sim);
    view.ellipsoids = vec![EllipsoidKind::Inertia];
    let site = sim.arms[0].controller.arm.site;
    let centre = sim.engine.data.site_xpos[site].cast::<f32>();
    let cam = OrbitCamera {
        target: centre,
        distance_m: 2.0,
        ..Default::default()
    };
    let mut scene = gpu.scene(&sim.engine.model, None).unwrap();
    let count = |view: &mut OverlayState, scene: &mut impedance_lab::render::SceneRenderer| {
        let overlays = view.build(&sim, &cam, SIZE.1 as f32);
        scene.set_overlays(&gpu.device, &gpu.queue, overlays);
        let frame = gpu
            .render(scene, &sim.engine.model, &sim.engine.data, &cam, SIZE)
            .unwrap();
        if std::env::var_os("IMPEDANCE_LAB_KEEP_IMAGES").is_some() {
            frame
                .save_png(&std::env::temp_dir().join(format!("ellipsoids_{}.png", view.ellipsoids.len())))
                .unwrap();
        }
        // orange (the inertia colour, 1.0 0.6 0.1) within ELLIPSOID_LARGEST_PX + 4 of the hand
        let c = cam.project(centre, SIZE).unwrap();
        let want = ellipsoid_color(EllipsoidKind::Inertia);
        let r = ELLIPSOID_LARGEST_PX as i32 + 4;
        let mut n = 0;
        for dy in -r..=r {
            for dx in -r..=r {
                let (x, y) = (c.0 as i32 + dx, c.1 as i32 + dy);
                if x < 0 || y < 0 || x >= SIZE.0 as i32 || y >= SIZE.1 as i32 {
                    continue;
                }
                let p = frame.pixel(x as u32, y as u32);
                let close = |k: usize| (f32::from(p[k]) / 255.0 - want[k]).abs() < 0.2;
                n += (close(0) && close(1) && close(2)) as usize;
            }
        }
        n
    };
    let with = count(&mut view, &mut scene);
    view.ellipsoids.clear();
    let without = count(&mut view, &mut scene);
    // three ellipses 2 px wide around a ~90 px figure add over a thousand orange pixels (the robot's own
    // reds and the ground give a few hundred near-orange ones without them)
    assert!(with > without + 500, "{with} orange pixels with, {without} without");
}
