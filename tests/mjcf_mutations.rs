//! Invariant: the MJCF loader never panics, whatever text it is given. Mutates real and malformed models
//! (deletions, duplications, swaps, dictionary insertions of MJCF tokens and bad numbers) and loads each result.
//! `MJCF_MUTATIONS=<n>` sets the number of mutants (default 3000); `MJCF_SEED` the random seed.

use impedance_lab::mjcf::{LoadOptions, load_str};
use std::path::{Path, PathBuf};

const DICT: &[&str] = &[
    "<body>",
    "</body>",
    "<body name=\"b\">",
    "<joint/>",
    "<joint type=\"slide\"/>",
    "<geom/>",
    "<inertial/>",
    "<default>",
    "</default>",
    "<default class=\"x\">",
    "class=\"x\"",
    "childclass=\"x\"",
    "<site/>",
    "<freejoint/>",
    "<joint type=\"ball\"/>",
    "<joint type=\"free\"/>",
    "range=\"0 1\"",
    "<motor joint=\"j\"/>",
    "nan",
    "inf",
    "-1",
    "0",
    "1e308",
    "-0",
    "1e-320",
    "\"",
    "<",
    ">",
    "/>",
    " ",
    "quat=\"0 0 0 0\"",
    "euler=\"1 2 3\"",
    "xyaxes=\"0 0 0 0 0 0\"",
    "zaxis=\"0 0 0\"",
    "fromto=\"0 0 0 0 0 0\"",
    "fullinertia=\"1 1 1 5 5 5\"",
    "diaginertia=\"-1 0 0\"",
    "mass=\"-1\"",
    "range=\"1 0\"",
    "size=\"0\"",
    "type=\"mesh\"",
    "type=\"box\"",
    "type=\"capsule\"",
    "mesh=\"m\"",
    "limited=\"true\"",
    "autolimits=\"false\"",
    "angle=\"degree\"",
    "eulerseq=\"ZYX\"",
    "&amp;",
    "&#x0;",
    "<!-- -->",
    "<![CDATA[x]]>",
    "é",
    "\u{1F600}",
    "<sensor>",
    "</sensor>",
    "<touch site=\"s\"/>",
    "<force site=\"s\" cutoff=\"1\"/>",
    "<framequat objtype=\"body\" objname=\"b\" reftype=\"site\" refname=\"s\"/>",
    "<user dim=\"3\"/>",
    "<accelerometer site=\"s\"/>",
    "noise=\"-1\"",
];

fn seeds() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<PathBuf> = vec![root.join("assets/baxter/baxter.xml")];
    for dir in [
        root.join("tests/data/malformed"),
        root.join("tests/data/constraints"),
        root.join("tests/data/sensors"),
        root.join("../shared/assets/menagerie"),
    ] {
        let Ok(rd) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                files.extend(std::fs::read_dir(&p).into_iter().flatten().flatten().map(|e| e.path()));
            } else {
                files.push(p);
            }
        }
    }
    files.sort();
    files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .collect()
}

fn boundary(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn mutate(rng: &mut fastrand::Rng, s: &mut String) {
    let n = rng.usize(1..=4);
    for _ in 0..n {
        let len = s.len();
        let a = boundary(s, rng.usize(0..=len));
        let b = boundary(s, (a + rng.usize(0..=64)).min(len));
        match rng.u8(0..5) {
            0 => s.replace_range(a..b, ""),
            1 => {
                let chunk = s[a..b].to_string();
                s.insert_str(b, &chunk);
            }
            2 => s.insert_str(a, DICT[rng.usize(0..DICT.len())]),
            3 => {
                let c = boundary(s, rng.usize(0..=len));
                let d = boundary(s, (c + rng.usize(0..=64)).min(len));
                let chunk = s[c..d].to_string();
                s.replace_range(a..b, &chunk);
            }
            _ => {
                // Replace a number-looking token with a bad one.
                let bad = ["nan", "inf", "-1e400", "1 2", "", "x"];
                s.replace_range(a..boundary(s, (a + 3).min(s.len())), bad[rng.usize(0..bad.len())]);
            }
        }
    }
}

#[test]
fn mutated_models_never_panic() {
    let count: usize = std::env::var("MJCF_MUTATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000);
    let seed: u64 = std::env::var("MJCF_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0x5eed);
    let seeds = seeds();
    assert!(seeds.len() > 20, "seed corpus");
    let mut rng = fastrand::Rng::with_seed(seed);
    let (mut ok, mut err) = (0usize, 0usize);
    for i in 0..count {
        let mut s = seeds[rng.usize(0..seeds.len())].clone();
        mutate(&mut rng, &mut s);
        // load, and step whatever loads: neither may panic (a model may diverge, which is reported, not a panic)
        let r = std::panic::catch_unwind(|| {
            let loaded = load_str(&s, "mutant.xml", Path::new("."), &LoadOptions::default())?;
            let mut engine = impedance_lab::dynamics::Engine::new(loaded.model);
            for _ in 0..5 {
                impedance_lab::sim::Simulator::step(&mut engine);
            }
            Ok::<_, impedance_lab::mjcf::MjcfError>(())
        });
        match r {
            Ok(Ok(())) => ok += 1,
            Ok(Err(_)) => err += 1,
            Err(_) => {
                let dump = std::env::temp_dir().join(format!("mjcf_mutant_{seed}_{i}.xml"));
                let _ = std::fs::write(&dump, &s);
                panic!("mutant {i} panicked; saved to {}", dump.display());
            }
        }
    }
    println!("{count} mutants: {ok} loaded and stepped, {err} refused, 0 panics");
    // most seeds are the malformed corpus, so most mutants are refused; the valid seeds (Baxter, Menagerie) must
    // still yield some loadable mutants (about 1.4 % with the default seed), or stepping is never exercised
    assert!(ok * 200 > count, "only {ok} of {count} mutants loaded");
}
