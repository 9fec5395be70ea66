//! The renderer places every mesh of the five Menagerie robots where MuJoCo 4.0.1 does: at each robot's first
//! keyframe, each mesh geom's drawn vertices in the world (the file read by the loader's STL/OBJ reader, scaled,
//! moved into the geom frame by the mesh's inertial frame, then `geom_xpos`/`geom_xmat` of the engine) span the
//! same world box as MuJoCo's `mesh_vert` of the vertices its faces use, within 1e-6 m per corner.
#![cfg(feature = "mujoco")]

use impedance_lab::meshes::load_model_meshes;
use impedance_lab::mujoco::MujocoSim;
use impedance_lab::robots::{RobotId, RobotScene};
use impedance_lab::sim::Simulator;
use std::path::Path;

const MENAGERIE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/menagerie_models");
/// Per box corner, metres: the f32 vertices (~1e-8 m rounding at 1 m) composed with f64 poses.
const TOL_M: f64 = 1e-6;

fn bounds(points: impl Iterator<Item = [f64; 3]>) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

#[test]
fn every_mesh_is_drawn_where_mujoco_puts_it() {
    for id in RobotId::ALL.into_iter().filter(|r| *r != RobotId::Baxter) {
        let scene = Path::new(MENAGERIE)
            .join(id.menagerie_folder().unwrap())
            .join(id.scene_file());
        let model = impedance_lab::mjcf::load_file(&scene, &Default::default())
            .unwrap()
            .model;
        let meshes = load_model_meshes(&model, &model.mesh_dir).unwrap();
        let qpos = model.keyframes.first().map(|k| k.qpos.clone());
        let mut mj = MujocoSim::load(&scene, None).unwrap();
        let key = mj.first_key_qpos();
        assert_eq!(key, qpos, "{id}: the keyframe read for drawing is MuJoCo's first");
        if let Some(q) = &key {
            let qvel = vec![0.0; mj.nv()];
            mj.set_state(0.0, q, &qvel);
        }
        let posed = RobotScene::posed(model, None, qpos);
        assert_eq!(mj.ngeom(), posed.model.geoms.len(), "{id}");
        let (mut n, mut worst) = (0, 0.0f64);
        for (g, geom) in posed.model.geoms.iter().enumerate() {
            let Some(m) = geom.mesh else { continue };
            let theirs = bounds(
                mj.mesh_geom_world_vertices(g)
                    .expect("a mesh geom in MuJoCo too")
                    .into_iter(),
            );
            let (p, r) = (&posed.data.geom_xpos[g], &posed.data.geom_xmat[g]);
            let ours = bounds(
                meshes[m]
                    .positions
                    .iter()
                    .map(|v| [0, 1, 2].map(|row| p[row] + (0..3).map(|c| r[(row, c)] * f64::from(v[c])).sum::<f64>())),
            );
            for k in 0..3 {
                worst = worst
                    .max((ours.0[k] - theirs.0[k]).abs())
                    .max((ours.1[k] - theirs.1[k]).abs());
            }
            n += 1;
        }
        eprintln!("{id}: {n} mesh geoms, worst world-box corner difference {worst:.2e} m");
        assert!(n > 5, "{id}");
        assert!(worst < TOL_M, "{id}: {worst:.3e} m");
    }
}
