//! MuJoCo's collision data of a mesh (hull graph, hill-climb seeds, polygons) against ours, and the Menagerie
//! meshes whose hulls are not yet MuJoCo's: shared by the collider and contact cross-checks.
#![allow(dead_code)]
#![cfg(feature = "mujoco")]

use impedance_lab::model::Model;
use impedance_lab::mujoco::MujocoSim;

/// A ragged array (entry i is `data[adr[i]..adr[i] + num[i]]`) as lists, in MuJoCo's integer type.
fn ragged(adr: &[u32], num: &[u32], data: &[u32]) -> Vec<Vec<i32>> {
    adr.iter()
        .zip(num)
        .map(|(&a, &n)| data[a as usize..(a + n) as usize].iter().map(|&x| x as i32).collect())
        .collect()
}

/// One mesh's collision data against MuJoCo's: the first difference, described.
pub fn compare_hull(theirs: &MujocoSim, model: &Model, k: usize) -> Result<(), String> {
    let mesh = &model.meshes[k];
    let Some(hull) = mesh.hull.as_deref() else {
        return Err("no hull".into());
    };
    let mj = theirs.mesh_collision(k).ok_or("MuJoCo has no mesh data")?;
    if hull.vert.len() != mj.vert.len() {
        return Err(format!("vertices: ours {}, MuJoCo {}", hull.vert.len(), mj.vert.len()));
    }
    for (a, b) in hull.vert.iter().zip(&mj.vert) {
        if (0..3).any(|k| a[k] != f64::from(b[k])) {
            return Err(format!("vertex {a:?} vs {b:?}"));
        }
    }
    let g = hull.graph.as_ref().ok_or("no graph")?;
    let nv = g.globalid.len();
    if mj.graph.len() < 2 {
        return Err("MuJoCo has no hull graph".into());
    }
    if mj.graph[0] as usize != nv || mj.graph[1] as usize != g.faces.len() {
        return Err(format!(
            "hull: ours {nv} vertices {} triangles, MuJoCo {} and {}",
            g.faces.len(),
            mj.graph[0],
            mj.graph[1]
        ));
    }
    let ours: Vec<i32> = g
        .edge_adr
        .iter()
        .map(|&x| x as i32)
        .chain(g.globalid.iter().map(|&x| x as i32))
        .chain(g.edge_localid.iter().copied())
        .chain(g.faces.iter().flat_map(|f| f.iter().map(|&x| x as i32)))
        .collect();
    if ours[..] != mj.graph[2..] {
        let at = ours.iter().zip(&mj.graph[2..]).position(|(a, b)| a != b);
        return Err(format!(
            "graph differs ({nv} vertices, {} triangles) from entry {at:?} of {}",
            g.faces.len(),
            ours.len()
        ));
    }
    let extrema: Vec<i32> = hull.extrema.iter().map(|&x| x as i32).collect();
    if extrema[..] != mj.extrema[..] {
        return Err("extrema differ".into());
    }
    let polys = ragged(&hull.poly_adr, &hull.poly_num, &hull.poly_vert);
    if polys != mj.polys {
        return Err(format!("polygons: ours {}, MuJoCo {}", polys.len(), mj.polys.len()));
    }
    for (a, b) in hull.poly_normal.iter().zip(&mj.polynormal) {
        if (0..3).any(|k| (a[k] - b[k]).abs() > 1e-12) {
            return Err(format!("polygon normal {a:?} vs {b:?}"));
        }
    }
    let map = ragged(&hull.map_adr, &hull.map_num, &hull.map);
    if map != mj.polymap {
        return Err("vertex-to-polygon map differs".into());
    }
    Ok(())
}

/// Menagerie collision meshes whose hulls are not yet MuJoCo's (scene folder, mesh name). qhull, which MuJoCo
/// builds its hulls with, merges nearly coplanar facets (its default pre-merge, `C-0`) and drops the vertices
/// that merging leaves redundant; `geometry::hull` builds qhull's own hull only where qhull merges nothing
/// (issue 20, open), so on CAD meshes with flat faces its hull keeps vertices MuJoCo's drops, or splits a flat
/// face into other triangles. qhull merges facets on every mesh listed here, mostly new facets into coplanar
/// horizon facets (`qh_mergecycle_all`; `scripts/qhull-trace/run POINTS T1` shows qhull's merges). This list
/// may only shrink.
pub const HULLS_NOT_YET_MUJOCOS: &[(&str, &str)] = &[
    ("franka_emika_panda", "link5_c0"),
    ("franka_emika_panda", "link5_c2"),
    ("ufactory_xarm7", "link_base"),
    ("ufactory_xarm7", "link2"),
    ("ufactory_xarm7", "link3"),
    ("ufactory_xarm7", "link4"),
    ("ufactory_xarm7", "link5"),
    ("ufactory_xarm7", "link6"),
    ("ufactory_xarm7", "end_tool"),
    ("ufactory_xarm7", "base_link"),
    ("ufactory_xarm7", "left_outer_knuckle"),
    ("ufactory_xarm7", "left_inner_knuckle"),
    ("ufactory_xarm7", "right_outer_knuckle"),
    ("ufactory_xarm7", "right_inner_knuckle"),
    ("kinova_gen3", "base_link"),
    ("kinova_gen3", "shoulder_link"),
    ("kinova_gen3", "half_arm_1_link"),
    ("kinova_gen3", "half_arm_2_link"),
    ("kinova_gen3", "forearm_link"),
    ("kinova_gen3", "spherical_wrist_1_link"),
    ("kinova_gen3", "spherical_wrist_2_link"),
    ("kinova_gen3", "bracelet_with_vision_link"),
    ("robotiq_2f85", "base_mount"),
    ("robotiq_2f85", "base"),
    ("robotiq_2f85", "driver"),
    ("robotiq_2f85", "coupler"),
    ("robotiq_2f85", "follower"),
    ("robotiq_2f85", "spring_link"),
    ("aloha", "vx300s_1_base"),
    ("aloha", "vx300s_2_shoulder"),
    ("aloha", "vx300s_3_upper_arm"),
    ("aloha", "vx300s_4_upper_forearm"),
    ("aloha", "vx300s_5_lower_forearm"),
    ("aloha", "vx300s_6_wrist"),
    ("aloha", "vx300s_7_gripper_prop"),
    ("aloha", "vx300s_7_gripper_bar"),
    ("aloha", "vx300s_7_gripper_wrist_mount"),
    ("aloha", "vx300s_8_custom_finger_left"),
    ("aloha", "vx300s_8_custom_finger_right"),
    ("aloha", "d405_solid"),
    ("aloha", "extrusion_2040_880"),
    ("aloha", "extrusion_150"),
    ("aloha", "corner_bracket"),
    ("aloha", "extrusion_1220"),
    ("aloha", "extrusion_1000"),
    ("aloha", "angled_extrusion"),
    ("aloha", "extrusion_600"),
    ("aloha", "overhead_mount"),
    ("aloha", "extrusion_2040_1000"),
    ("aloha", "wormseye_mount"),
];

/// Whether mesh `k` of `scene` (a path under the Menagerie folder) is on [`HULLS_NOT_YET_MUJOCOS`].
pub fn hull_known_to_differ(scene: &str, model: &Model, k: usize) -> bool {
    let folder = scene.split('/').next().unwrap_or_default();
    HULLS_NOT_YET_MUJOCOS
        .iter()
        .any(|&(f, m)| f == folder && m == model.meshes[k].name)
}

/// Whether every mesh of `model` that MuJoCo collides (builds a hull for) has MuJoCo's hull data, so that the
/// model's contacts can be compared with MuJoCo's.
pub fn every_hull_is_mujocos(theirs: &MujocoSim, model: &Model) -> bool {
    (0..model.meshes.len())
        .all(|k| theirs.mesh_collision(k).is_none_or(|m| m.graph.len() < 2) || compare_hull(theirs, model, k).is_ok())
}
