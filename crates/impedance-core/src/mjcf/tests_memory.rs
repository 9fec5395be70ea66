//! A model loaded from memory ([`load_memory`], from a [`MemoryFiles`] filled from a folder or a `.zip` of it)
//! is bit for bit the model [`load_file`] loads from disk (every Menagerie scene in the shared assets, meshes
//! included); missing includes, escaping paths and the set's limits are refused naming the file.

use super::tests_mesh::assets;
use super::{LoadOptions, load_file, load_memory};
use crate::files::{MemoryFiles, MemoryLimits};
use std::io::Write;
use std::path::{Path, PathBuf};

const ROBOTS: [&str; 6] = [
    "franka_emika_panda",
    "kuka_iiwa_14",
    "ufactory_xarm7",
    "kinova_gen3",
    "aloha",
    "robotiq_2f85",
];

/// Every file under `dir`, by its path relative to `dir`'s parent ('/'-separated, the folder name first).
fn folder_files(dir: &Path) -> Vec<(String, PathBuf)> {
    let base = dir.parent().unwrap();
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
            } else {
                let rel = p.strip_prefix(base).unwrap().to_string_lossy().replace('\\', "/");
                out.push((rel, p));
            }
        }
    }
    out.sort();
    out
}

/// A zip of the folder: its XML files deflated, the rest stored, behind one directory entry per folder.
fn zip_folder(files: &[(String, PathBuf)]) -> Vec<u8> {
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let deflated = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let stored = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    let mut dirs = std::collections::BTreeSet::new();
    for (rel, path) in files {
        if let Some((d, _)) = rel.rsplit_once('/')
            && dirs.insert(d.to_string())
        {
            w.add_directory(format!("{d}/"), stored).unwrap();
        }
        let opts = if rel.ends_with(".xml") { deflated } else { stored };
        w.start_file(rel.as_str(), opts).unwrap();
        w.write_all(&std::fs::read(path).unwrap()).unwrap();
    }
    w.finish().unwrap().into_inner()
}

/// The model as text with `mesh_dir` (which names the folder on disk, the path in the set in memory) blanked.
fn fingerprint(mut m: crate::Model) -> String {
    m.mesh_dir = PathBuf::new();
    format!("{m:?}")
}

#[test]
fn menagerie_scenes_load_from_memory_as_from_disk() {
    let root = assets();
    assert!(
        root.is_dir(),
        "the shared Menagerie assets are missing: {}",
        root.display()
    );
    let mut scenes = 0;
    for robot in ROBOTS {
        let dir = root.join(robot);
        let scene = dir.join("scene.xml");
        assert!(scene.is_file(), "{}", scene.display());
        let disk = load_file(&scene, &LoadOptions::default()).unwrap();
        let files = folder_files(&dir);
        let mut set = MemoryFiles::new();
        for (rel, path) in &files {
            set.insert(rel, std::fs::read(path).unwrap()).unwrap();
        }
        let mem = load_memory(&set, &format!("{robot}/scene.xml"), &LoadOptions::default()).unwrap();
        let read = mem.model.meshes.iter().filter(|m| m.read).count();
        assert_eq!(read, disk.model.meshes.iter().filter(|m| m.read).count(), "{robot}");
        assert!(read > 0, "{robot}: meshes are read from memory");
        let mesh_dir = mem.model.mesh_dir.to_string_lossy().into_owned();
        assert!(
            mesh_dir == robot || mesh_dir.starts_with(&format!("{robot}/")),
            "{robot}: {mesh_dir}"
        );
        let m = &mem.model.meshes[0];
        assert!(
            set.get(&mem.model.mesh_dir.join(&m.file).to_string_lossy()).is_some(),
            "{robot}"
        );
        assert_eq!(mem.warnings.len(), disk.warnings.len(), "{robot}");
        let reference = fingerprint(disk.model);
        assert_eq!(fingerprint(mem.model), reference, "{robot}: memory vs disk");

        // The same from a zip of the folder, its wrapping folder stripped.
        let mut zipped = MemoryFiles::from_zip(&zip_folder(&files)).unwrap();
        assert_eq!(zipped.len(), files.len(), "{robot}");
        assert_eq!(zipped.total_bytes(), set.total_bytes(), "{robot}");
        assert_eq!(zipped.strip_common_folder().as_deref(), Some(robot));
        let candidates = zipped.model_candidates();
        assert_eq!(candidates[0], "scene.xml", "{robot}: {candidates:?}");
        let from_zip = load_memory(&zipped, &candidates[0], &LoadOptions::default()).unwrap();
        assert_eq!(fingerprint(from_zip.model), reference, "{robot}: zip vs disk");
        scenes += 1;
    }
    assert_eq!(scenes, 6);
}

fn set_of(files: &[(&str, &str)]) -> MemoryFiles {
    let mut s = MemoryFiles::new();
    for (p, t) in files {
        s.insert(p, t.as_bytes().to_vec()).unwrap();
    }
    s
}

fn err(set: &MemoryFiles, main: &str) -> String {
    match load_memory(set, main, &LoadOptions::default()) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn includes_resolve_in_the_set_as_on_disk() {
    let body = r#"<worldbody><body><joint/><geom size="0.1"/></body></worldbody>"#;
    // Main file's folder first, then the including file's (sub/a.xml includes b.xml: r/b.xml wins).
    let set = set_of(&[
        (
            "r/main.xml",
            r#"<mujoco><include file="sub/a.xml"/><include file="./body.xml"/></mujoco>"#,
        ),
        (
            "r/sub/a.xml",
            r#"<mujoco><include file="b.xml"/><include file="c.xml"/></mujoco>"#,
        ),
        ("r/b.xml", r#"<mujoco><option timestep="0.004"/></mujoco>"#),
        ("r/sub/b.xml", r#"<mujoco><option timestep="0.005"/></mujoco>"#),
        ("r/sub/c.xml", r#"<mujoco><site/></mujoco>"#),
        ("r/body.xml", &format!("<mujoco>{body}</mujoco>")),
    ]);
    let l = load_memory(&set, "r/main.xml", &LoadOptions::default()).unwrap();
    assert_eq!(l.model.opt.timestep_s, 0.004);
    assert_eq!(l.model.bodies.len(), 2);
    // A missing include names the file and where it was looked for.
    let set = set_of(&[("r/main.xml", r#"<mujoco><include file="parts/arm.xml"/></mujoco>"#)]);
    assert_eq!(
        err(&set, "r/main.xml"),
        "r/main.xml:1:9: <include> attribute 'file': cannot open included file 'parts/arm.xml' (looked for \
         r/parts/arm.xml)"
    );
    // Included twice under two spellings of one path: refused as MuJoCo refuses a repeat.
    let set = set_of(&[
        (
            "main.xml",
            r#"<mujoco><include file="a.xml"/><include file="x/../a.xml"/></mujoco>"#,
        ),
        ("a.xml", r#"<mujoco><site/></mujoco>"#),
    ]);
    assert!(
        err(&set, "main.xml").contains("file 'x/../a.xml' is already included"),
        "{}",
        err(&set, "main.xml")
    );
    // Out of the set: nothing outside its root is found.
    let set = set_of(&[("r/main.xml", r#"<mujoco><include file="../../etc/x.xml"/></mujoco>"#)]);
    let e = err(&set, "r/main.xml");
    assert!(e.contains("cannot open included file '../../etc/x.xml'"), "{e}");
    assert_eq!(
        err(&set, "../main.xml"),
        "../main.xml: the path leaves the set's root folder ('..')"
    );
    assert_eq!(
        err(&set, "r/scene.xml"),
        "r/scene.xml: no such file in the model's files"
    );
    let mut bad = MemoryFiles::new();
    bad.insert("m.xml", vec![b'<', 0xff]).unwrap();
    assert_eq!(err(&bad, "m.xml"), "m.xml: not UTF-8 text (byte 1)");
}

#[test]
fn meshes_come_from_the_set_and_absent_ones_behave_as_on_disk() {
    let stl = std::fs::read(assets().join("kuka_iiwa_14/assets/link_0.obj")).ok();
    let model = |file: &str| {
        format!(
            r#"<mujoco><compiler meshdir="../meshes"/><asset><mesh name="m" file="{file}"/></asset>
<worldbody><body><joint/><geom type="mesh" mesh="m"/></body></worldbody></mujoco>"#
        )
    };
    let mut set = set_of(&[("robot/xml/main.xml", &model("link.obj"))]);
    // meshdir ../meshes from robot/xml is robot/meshes.
    let e = err(&set, "robot/xml/main.xml");
    assert!(
        e.contains("mesh geoms whose files are absent: robot/meshes/link.obj"),
        "{e}"
    );
    if let Some(stl) = stl {
        set.insert("robot/meshes/link.obj", stl).unwrap();
        let l = load_memory(&set, "robot/xml/main.xml", &LoadOptions::default()).unwrap();
        assert!(l.model.meshes[0].read);
        assert_eq!(l.model.mesh_dir, Path::new("robot/meshes"));
        assert!(l.model.bodies[1].inertial.mass_kg > 0.0);
    } else {
        panic!("the shared Menagerie assets are missing");
    }
    // meshdir "../meshes" from the set's root leaves the set: the mesh is absent, not read from elsewhere.
    let e = err(&set_of(&[("main.xml", &model("link.stl"))]), "main.xml");
    assert!(
        e.contains("mesh geoms whose files are absent: ../meshes/link.stl"),
        "{e}"
    );
    // A malformed mesh names its path in the set.
    let mut set = set_of(&[(
        "main.xml",
        r#"<mujoco><asset><mesh name="m" file="m.obj"/></asset>
<worldbody><body><joint/><geom type="mesh" mesh="m"/></body></worldbody></mujoco>"#,
    )]);
    set.insert("m.obj", b"v 0 0 zz\n".to_vec()).unwrap();
    let e = err(&set, "main.xml");
    assert!(e.starts_with("main.xml:1:") && e.contains("m.obj:"), "{e}");
}

#[test]
fn zip_limits_hold_for_models() {
    let limits = MemoryLimits {
        max_files: 1,
        max_total_bytes: 1 << 20,
    };
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    let opts = zip::write::SimpleFileOptions::default();
    for name in ["r/scene.xml", "r/panda.xml"] {
        w.start_file(name, opts).unwrap();
        w.write_all(b"<mujoco/>").unwrap();
    }
    let zip = w.finish().unwrap().into_inner();
    let e = MemoryFiles::from_zip_with_limits(&zip, limits).unwrap_err().to_string();
    assert_eq!(e, "r/panda.xml: more than the set's limit of 1 files");
}

#[test]
fn a_flattened_menagerie_folder_loads_as_from_disk_and_ambiguous_names_are_refused() {
    // Files picked together in a browser's chooser arrive by name only: every file of the folder at its name.
    for robot in ["franka_emika_panda", "kinova_gen3", "aloha"] {
        let dir = assets().join(robot);
        let disk = load_file(&dir.join("scene.xml"), &LoadOptions::default()).unwrap();
        let mut flat = MemoryFiles::new();
        for (rel, path) in folder_files(&dir) {
            let name = rel.rsplit('/').next().unwrap();
            flat.insert(name, std::fs::read(&path).unwrap()).unwrap();
        }
        assert!(flat.paths().all(|p| !p.contains('/')), "{robot}: flat");
        assert_eq!(flat.model_candidates()[0], "scene.xml", "{robot}");
        let mem = load_memory(&flat, "scene.xml", &LoadOptions::default()).unwrap();
        let read = mem.model.meshes.iter().filter(|m| m.read).count();
        assert!(read > 0, "{robot}: meshes found by name");
        assert_eq!(read, disk.model.meshes.iter().filter(|m| m.read).count(), "{robot}");
        assert_eq!(
            fingerprint(mem.model),
            fingerprint(disk.model),
            "{robot}: flattened vs disk"
        );
    }
    // Two files of a mesh's name, neither at its path: the error names both.
    let mut set = set_of(&[(
        "r/main.xml",
        r#"<mujoco><compiler meshdir="assets"/><asset><mesh name="m" file="link.obj"/></asset>
<worldbody><body><joint/><geom type="mesh" mesh="m"/></body></worldbody></mujoco>"#,
    )]);
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n";
    set.insert("r/visual/link.obj", obj.as_bytes().to_vec()).unwrap();
    set.insert("r/collision/link.obj", obj.as_bytes().to_vec()).unwrap();
    let e = err(&set, "r/main.xml");
    assert!(
        e.contains(
            "r/assets/link.obj: not in the model's files at that path, and both r/collision/link.obj and \
                    r/visual/link.obj have its name"
        ),
        "{e}"
    );
    // Two mesh paths of one name, the picked files holding one file of it: one file for two meshes is refused.
    let mut flat = set_of(&[(
        "main.xml",
        r#"<mujoco><asset><mesh name="v" file="visual/link.obj"/><mesh name="c" file="collision/link.obj"/></asset>
<worldbody><body><joint/><geom type="mesh" mesh="v"/><geom type="mesh" mesh="c"/></body></worldbody></mujoco>"#,
    )]);
    flat.insert("link.obj", obj.as_bytes().to_vec()).unwrap();
    assert_eq!(
        err(&flat, "main.xml"),
        "visual/link.obj and collision/link.obj: both found by name as link.obj, one file for two (give the files \
         with their folders: the folder itself or a .zip of it)"
    );
}
