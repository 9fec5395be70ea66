//! Every contact parameter the loader compiles equals MuJoCo 4.0.1's compiled `mjModel` exactly: each geom's
//! condim, friction, solmix, solref, solimp, margin, gap and priority; each pair (`pairs[i]` is MuJoCo's pair i:
//! geoms, dim, friction, solref, solreffriction, solimp, margin, gap, signature, name); each exclude (by body
//! pair: signature and name, in MuJoCo's order); and the contact options (cone, impratio, o_margin, o_solref,
//! o_solimp, o_friction, ccd_iterations, ccd_tolerance, the override/filterparent/multiccd/contact flags) — for
//! every Menagerie file in the shared folders MuJoCo loads (ALOHA and the Robotiq 2F-85 with their elliptic
//! cones, impratio 10 and excludes among them) and the authored files in `tests/data/contact/` (pairs with and
//! without their own attributes, pair default classes, excludes, geom classes, solmix and priorities, option
//! overrides, discardvisual).
#![cfg(feature = "mujoco")]

use impedance_lab::Model;
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::model::{Cone, body_pair_signature};
use impedance_lab::mujoco::MujocoSim;
use std::path::{Path, PathBuf};

fn xml_files_in(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        panic!("missing {}", dir.display())
    };
    let mut out: Vec<PathBuf> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    out.sort();
    out
}

/// Every MJCF file of the shared Menagerie folders (as `tests/crosscheck_loader.rs` finds them).
fn menagerie_files() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/assets");
    let mut out = Vec::new();
    for dir in ["menagerie_models", "menagerie"] {
        let Ok(models) = std::fs::read_dir(root.join(dir)) else {
            panic!("missing {}", root.join(dir).display())
        };
        for m in models.flatten().filter(|m| m.path().is_dir()) {
            out.extend(xml_files_in(&m.path()));
        }
    }
    out.sort();
    out
}

fn authored_files() -> Vec<PathBuf> {
    xml_files_in(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/contact"))
}

/// What one comparison found, for the summary and the coverage checks.
#[derive(Default)]
struct Seen {
    geoms: usize,
    pairs: usize,
    excludes: usize,
    elliptic: bool,
    impratio_10: bool,
    condims: std::collections::BTreeSet<i32>,
    priorities: std::collections::BTreeSet<i32>,
}

/// Asserts that every compiled contact parameter of `m` equals MuJoCo's for file `name`.
fn compare(name: &str, m: &Model, mj: &MujocoSim, seen: &mut Seen) {
    assert_eq!(m.geoms.len(), mj.ngeom(), "{name}: ngeom");
    let (condim, friction, solmix) = (mj.geom_condim(), mj.geom_friction(), mj.geom_solmix());
    let (solref, solimp, margin, gap, priority) = (
        mj.geom_solref(),
        mj.geom_solimp(),
        mj.geom_margin(),
        mj.geom_gap(),
        mj.geom_priority(),
    );
    for (k, g) in m.geoms.iter().enumerate() {
        let gname = g.name.clone().unwrap_or_else(|| format!("#{k}"));
        let c = &g.contact;
        let what = |field: &str| format!("{name}: geom {gname} {field}");
        assert_eq!(c.condim.dim() as i32, condim[k], "{}", what("condim"));
        assert_eq!(&c.friction[..], &friction[3 * k..3 * k + 3], "{}", what("friction"));
        assert_eq!(c.solmix, solmix[k], "{}", what("solmix"));
        assert_eq!(&c.solref[..], &solref[2 * k..2 * k + 2], "{}", what("solref"));
        assert_eq!(&c.solimp[..], &solimp[5 * k..5 * k + 5], "{}", what("solimp"));
        assert_eq!(c.margin_m, margin[k], "{}", what("margin"));
        assert_eq!(c.gap_m, gap[k], "{}", what("gap"));
        assert_eq!(c.priority, priority[k], "{}", what("priority"));
        seen.condims.insert(condim[k]);
        seen.priorities.insert(priority[k]);
    }
    seen.geoms += m.geoms.len();

    assert_eq!(m.pairs.len(), mj.npair(), "{name}: npair");
    for (i, p) in m.pairs.iter().enumerate() {
        let what = |field: &str| format!("{name}: pair {i} ({:?}) {field}", p.name);
        assert_eq!(p.geom1 as i32, mj.pair_geom1()[i], "{}", what("geom1"));
        assert_eq!(p.geom2 as i32, mj.pair_geom2()[i], "{}", what("geom2"));
        let sig = body_pair_signature(m.geoms[p.geom1].body, m.geoms[p.geom2].body);
        assert_eq!(sig as i32, mj.pair_signature()[i], "{}", what("signature"));
        assert_eq!(p.condim.dim() as i32, mj.pair_dim()[i], "{}", what("dim"));
        assert_eq!(
            &p.friction[..],
            &mj.pair_friction()[5 * i..5 * i + 5],
            "{}",
            what("friction")
        );
        assert_eq!(&p.solref[..], &mj.pair_solref()[2 * i..2 * i + 2], "{}", what("solref"));
        assert_eq!(
            &p.solreffriction[..],
            &mj.pair_solreffriction()[2 * i..2 * i + 2],
            "{}",
            what("solreffriction")
        );
        assert_eq!(&p.solimp[..], &mj.pair_solimp()[5 * i..5 * i + 5], "{}", what("solimp"));
        assert_eq!(p.margin_m, mj.pair_margin()[i], "{}", what("margin"));
        assert_eq!(p.gap_m, mj.pair_gap()[i], "{}", what("gap"));
        assert_eq!(p.name, mj.pair_name(i).unwrap_or_default(), "{}", what("name"));
    }
    seen.pairs += m.pairs.len();

    assert_eq!(m.excludes.len(), mj.nexclude(), "{name}: nexclude");
    for (i, x) in m.excludes.iter().enumerate() {
        let what = |field: &str| format!("{name}: exclude {i} ({:?}) {field}", x.name);
        assert!(x.body1 <= x.body2, "{}", what("body order"));
        let sig = body_pair_signature(x.body1, x.body2);
        assert_eq!(sig as i32, mj.exclude_signature()[i], "{}", what("signature"));
        assert_eq!(x.name, mj.exclude_name(i).unwrap_or_default(), "{}", what("name"));
    }
    seen.excludes += m.excludes.len();

    let o = &m.opt.contact;
    let cone = match o.cone {
        Cone::Pyramidal => 0,
        Cone::Elliptic => 1,
    };
    assert_eq!(cone, mj.opt_cone(), "{name}: cone");
    assert_eq!(o.impratio, mj.opt_impratio(), "{name}: impratio");
    assert_eq!(o.o_margin_m, mj.opt_o_margin(), "{name}: o_margin");
    assert_eq!(o.o_solref, mj.opt_o_solref(), "{name}: o_solref");
    assert_eq!(o.o_solimp, mj.opt_o_solimp(), "{name}: o_solimp");
    assert_eq!(o.o_friction, mj.opt_o_friction(), "{name}: o_friction");
    assert_eq!(
        o.ccd_iterations as i32,
        mj.opt_ccd_iterations(),
        "{name}: ccd_iterations"
    );
    assert_eq!(o.ccd_tolerance, mj.opt_ccd_tolerance(), "{name}: ccd_tolerance");
    let (enable, disable) = (mj.opt_enableflags(), mj.opt_disableflags());
    assert_eq!(
        o.override_enabled,
        enable & MujocoSim::ENABLE_OVERRIDE != 0,
        "{name}: override"
    );
    assert_eq!(
        o.filterparent_enabled,
        disable & MujocoSim::DISABLE_FILTERPARENT == 0,
        "{name}: filterparent"
    );
    assert_eq!(
        o.multiccd_enabled,
        disable & MujocoSim::DISABLE_MULTICCD == 0,
        "{name}: multiccd"
    );
    assert_eq!(
        m.opt.contact_enabled,
        disable & MujocoSim::DISABLE_CONTACT == 0,
        "{name}: contact flag"
    );
    seen.elliptic |= o.cone == Cone::Elliptic;
    seen.impratio_10 |= o.impratio == 10.0;
}

#[test]
fn menagerie_contact_parameters_are_mujoco_s() {
    let mut seen = Seen::default();
    let mut compared = Vec::new();
    for f in menagerie_files() {
        let name = f.display().to_string();
        let Ok(mj) = MujocoSim::load(&f, None) else {
            continue; // a fragment made to be included
        };
        let l = load_file(&f, &LoadOptions::default()).unwrap_or_else(|e| panic!("{name}: MuJoCo loads it:\n{e}"));
        compare(&name, &l.model, &mj, &mut seen);
        compared.push(name);
    }
    eprintln!(
        "compared {} files: {} geoms, {} pairs, {} excludes, condims {:?}, priorities {:?}",
        compared.len(),
        seen.geoms,
        seen.pairs,
        seen.excludes,
        seen.condims,
        seen.priorities
    );
    for must in [
        "aloha/scene.xml",
        "robotiq_2f85/scene.xml",
        "kinova_gen3/scene.xml",
        "panda.xml",
    ] {
        assert!(
            compared.iter().any(|c| c.ends_with(must)),
            "{must} not compared: {compared:?}"
        );
    }
    assert!(
        seen.elliptic && seen.impratio_10,
        "no elliptic cone with impratio 10 compared"
    );
    assert!(seen.excludes >= 20, "{} excludes", seen.excludes);
    assert!(
        seen.condims.len() >= 2 && seen.priorities.len() >= 2,
        "{:?} {:?}",
        seen.condims,
        seen.priorities
    );
}

#[test]
fn authored_contact_files_are_compiled_as_mujoco_compiles_them() {
    let mut seen = Seen::default();
    let files = authored_files();
    assert!(files.len() >= 6, "{files:?}");
    for f in &files {
        let name = f.display().to_string();
        let mj = MujocoSim::load(f, None).unwrap_or_else(|e| panic!("{e}"));
        let l = load_file(f, &LoadOptions::default()).unwrap_or_else(|e| panic!("{name}:\n{e}"));
        compare(&name, &l.model, &mj, &mut seen);
    }
    assert!(
        seen.pairs >= 10 && seen.excludes >= 5,
        "{} pairs, {} excludes",
        seen.pairs,
        seen.excludes
    );
    assert_eq!(seen.condims, [1, 3, 4, 6].into());
    assert!(seen.elliptic && seen.impratio_10);
}
