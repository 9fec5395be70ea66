//! Every built-in robot is drawn as it looks: one off-screen frame per robot (at its first keyframe, framed whole,
//! from the shared Menagerie copies and Baxter's meshes) matches its golden PNG within the renderer's golden
//! tolerance (`tests/support/snapshot.rs`), every mesh of each model loads (OBJ and STL), the collision geoms give
//! way to the visual ones, and each robot's colours are its materials' (Panda white and dark grey, iiwa orange).

mod support;

use impedance_lab::meshes::load_draw_meshes;
use impedance_lab::render::scene::{DrawList, GeomVisibility, geom_color, is_visual};
use impedance_lab::render::{CameraPreset, Frame};
use impedance_lab::robots::{RobotId, RobotScene};
use std::path::{Path, PathBuf};

const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");
const BAXTER_MESHES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/baxter/meshes");
const SIZE: (u32, u32) = (480, 360);

fn scene_path(id: RobotId) -> PathBuf {
    Path::new(MENAGERIE)
        .join(id.menagerie_folder().unwrap())
        .join(id.scene_file())
}

/// The robot posed as `render --robot` poses it, from the shared copies.
fn robot(id: RobotId) -> RobotScene {
    if id == RobotId::Baxter {
        let model = impedance_lab::mjcf::load_str(
            impedance_lab::scenario::BAXTER_XML,
            "baxter.xml",
            Path::new("assets/baxter"),
            &impedance_lab::mjcf::LoadOptions::default(),
        )
        .unwrap()
        .model;
        let meshes = load_draw_meshes(&model, Path::new(BAXTER_MESHES)).expect("Baxter's meshes");
        return RobotScene::posed(model, Some(meshes), None);
    }
    let scene = RobotScene::load(&scene_path(id)).unwrap_or_else(|e| panic!("{id}: {e}"));
    assert!(scene.note.is_none(), "{id}: {:?}", scene.note);
    scene
}

/// The fraction of the frame's pixels for which `class(r, g, b)` holds.
fn fraction(frame: &Frame, class: impl Fn(u8, u8, u8) -> bool) -> f64 {
    let n = frame.rgba.chunks_exact(4).filter(|p| class(p[0], p[1], p[2])).count();
    n as f64 / (frame.rgba.len() / 4) as f64
}

#[test]
fn keyframes_are_read_through_includes() {
    let first_key = |id: RobotId| {
        let model = impedance_lab::mjcf::load_file(&scene_path(id), &Default::default())
            .expect("loads")
            .model;
        model.keyframes.first().map(|k| k.qpos.clone())
    };
    // ALOHA's keyframe is in keyframe_ctrl.xml, included by aloha.xml, included by scene.xml
    let q = first_key(RobotId::Aloha).expect("ALOHA's neutral_pose");
    assert_eq!(q[1], -0.96);
    assert_eq!(q[2], 1.16);
    let q = first_key(RobotId::Iiwa14).expect("iiwa's home");
    // the file writes -1.5708 (not π/2)
    assert_eq!(q[3], "-1.5708".parse::<f64>().unwrap());
}

#[test]
fn every_mesh_loads_and_the_collision_geoms_give_way() {
    for id in RobotId::ALL {
        let r = robot(id);
        let meshes = r.meshes.as_deref().unwrap();
        assert_eq!(meshes.len(), r.model.meshes.len(), "{id}");
        assert!(meshes.iter().all(|m| m.triangle_count() > 0), "{id}");
        let list = DrawList::new(&r.model, Some(meshes));
        // a collision geom is drawn only on a body without a visual geom (xArm7's links are one geom each, both)
        let visual_bodies: Vec<usize> = list
            .geoms
            .iter()
            .map(|&(g, _)| &r.model.geoms[g])
            .filter(|g| is_visual(g))
            .map(|g| g.body)
            .collect();
        for &(g, _) in &list.geoms {
            let geom = &r.model.geoms[g];
            assert!(
                is_visual(geom)
                    || geom.kind == impedance_lab::model::GeomKind::Plane
                    || !visual_bodies.contains(&geom.body),
                "{id}: collision geom {g} drawn beside a visual one"
            );
        }
        // switching the collision geoms on draws more
        let all = DrawList::with_visibility(
            &r.model,
            Some(meshes),
            &GeomVisibility {
                collision: true,
                ..GeomVisibility::default()
            },
        );
        assert!(all.geoms.len() >= list.geoms.len(), "{id}");
        if matches!(id, RobotId::Panda | RobotId::Iiwa14 | RobotId::Aloha) {
            assert!(all.geoms.len() > list.geoms.len(), "{id}: separate collision geoms");
        }
        let bounds = list.world_bounds(&r.model, &r.data, Some(meshes)).expect("bounds");
        let extent: Vec<f32> = (0..3).map(|k| bounds.1[k] - bounds.0[k]).collect();
        eprintln!("{id}: {} geoms drawn, extent {extent:?} m", list.geoms.len());
        assert!(extent.iter().all(|e| *e > 0.05 && *e < 3.0), "{id}: {extent:?}");
    }
}

#[test]
fn panda_and_iiwa_take_their_material_colours() {
    let panda = robot(RobotId::Panda);
    let white = panda.model.materials.iter().position(|m| m.name == "white").unwrap();
    let g = panda
        .model
        .geoms
        .iter()
        .position(|g| g.material == Some(white))
        .unwrap();
    assert_eq!(geom_color(&panda.model, g), [1.0, 1.0, 1.0, 1.0]);
    let iiwa = robot(RobotId::Iiwa14);
    let orange = iiwa.model.materials.iter().position(|m| m.name == "orange").unwrap();
    let g = iiwa
        .model
        .geoms
        .iter()
        .position(|g| g.material == Some(orange))
        .unwrap();
    assert_eq!(geom_color(&iiwa.model, g), [1.0, 0.423529, 0.0392157, 1.0]);
}

#[test]
fn every_robot_matches_its_golden() {
    let Some(gpu) = support::gpu::offscreen() else { return };
    for id in RobotId::ALL {
        let r = robot(id);
        let camera = r.camera(CameraPreset::Default, SIZE.0 as f32 / SIZE.1 as f32);
        let mut scene = gpu.scene(&r.model, r.meshes.as_deref()).expect("scene");
        scene.tint_limits = false;
        let frame = gpu
            .render(&mut scene, &r.model, &r.data, &camera, SIZE)
            .expect("render");
        assert!(!frame.primitive_fallback, "{id}");
        // the floor is dark blue-grey and the background darker: near-white, orange and dark grey are the robot's
        let white = fraction(&frame, |r, g, b| r > 200 && g > 200 && b > 200);
        let orange = fraction(&frame, |r, g, b| r > 150 && (40..150).contains(&g) && b < 60);
        let grey = fraction(&frame, |r, g, b| {
            r.abs_diff(g) < 12 && g.abs_diff(b) < 12 && (40..140).contains(&r)
        });
        eprintln!("{id}: white {white:.3}, orange {orange:.3}, grey {grey:.3}");
        match id {
            // white and off-white links with dark grey joints
            RobotId::Panda => assert!(white > 0.03 && grey > 0.003, "{id}"),
            // orange joint housings, grey links
            RobotId::Iiwa14 => assert!(orange > 0.01 && grey > 0.01, "{id}"),
            _ => {}
        }
        support::snapshot::snapshot(&frame, &format!("robot_{}", id.name()));
    }
}
