//! `<include>` as MuJoCo 4.0.1 resolves it (checked with its Python bindings on the same files): the included
//! root's children replace the element, paths relative to the main file's directory first, then to the
//! including file's; messages from an included file name that file and line; cycles, repeats, missing and empty
//! files and too deep nesting are refused at the including `<include>`.

use super::{LoadOptions, MjcfError, load_file, load_str};
use std::path::{Path, PathBuf};

struct Dir(PathBuf);
impl Dir {
    fn new(tag: &str) -> Dir {
        let d = std::env::temp_dir().join(format!("impedance-include-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("sub")).unwrap();
        Dir(d)
    }
    fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }
}
impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn err(path: &Path) -> String {
    match load_file(path, &LoadOptions::default()) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn included_children_replace_the_element_anywhere() {
    let d = Dir::new("ok");
    let main = d.write(
        "main.xml",
        r#"<mujoco>
  <include file="sub/a.xml"/>
  <worldbody>
    <body name="b1" pos="0 0 1"><joint/><geom size="0.1"/><include file="sub/parts.xml"/></body>
  </worldbody>
</mujoco>"#,
    );
    d.write("sub/a.xml", r#"<mujoco><include file="b.xml"/></mujoco>"#);
    // Only beside the including file: found there.
    d.write("sub/b.xml", r#"<mujoco><option timestep="0.005"/></mujoco>"#);
    // The root's name does not matter.
    d.write(
        "sub/parts.xml",
        r#"<anything><site name="s"/><geom name="g2" size="0.2"/></anything>"#,
    );
    let l = load_file(&main, &LoadOptions::default()).unwrap();
    assert_eq!(l.model.opt.timestep_s, 0.005);
    assert_eq!(l.model.geoms.len(), 2);
    assert_eq!(l.model.sites[0].name, "s");
    // Present in the main file's directory too: MuJoCo takes that one.
    d.write("b.xml", r#"<mujoco><option timestep="0.007"/></mujoco>"#);
    let l = load_file(&main, &LoadOptions::default()).unwrap();
    assert_eq!(l.model.opt.timestep_s, 0.007);
    // load_str resolves against its base_dir as the main file's directory.
    let text = std::fs::read_to_string(&main).unwrap();
    let l = load_str(&text, "text", &d.0, &LoadOptions::default()).unwrap();
    assert_eq!(l.model.opt.timestep_s, 0.007);
}

#[test]
fn messages_name_the_included_file_and_line() {
    let d = Dir::new("where");
    let main = d.write("main.xml", "<mujoco>\n  <include file=\"sub/w.xml\"/>\n</mujoco>");
    d.write(
        "sub/w.xml",
        "<mujoco>\n<option bogus=\"1\"/>\n<worldbody>\n  <geom size=\"-1\"/>\n</worldbody>\n</mujoco>",
    );
    let e = err(&main);
    let w = d.0.join("sub/w.xml").display().to_string();
    assert!(e.starts_with(&format!("{w}:4:")), "{e}");
    d.write("sub/w.xml", "<mujoco>\n<option bogus=\"1\"/>\n</mujoco>");
    let l = load_file(&main, &LoadOptions::default()).unwrap();
    assert_eq!((l.warnings[0].file.as_str(), l.warnings[0].line), (w.as_str(), 2));
    d.write("sub/w.xml", "<mujoco>\n<option>\n</mujoco>");
    let e = err(&main);
    assert!(e.starts_with(&format!("{w}:3:")) && e.contains("XML error"), "{e}");
}

#[test]
fn bad_includes_are_refused_at_the_include() {
    let d = Dir::new("bad");
    let main = d.write("main.xml", "<mujoco>\n  <include file=\"a.xml\"/>\n</mujoco>");
    d.write("a.xml", "<mujoco>\n\n  <include file=\"main.xml\"/>\n</mujoco>");
    let m = main.display().to_string();
    let a = d.0.join("a.xml").display().to_string();
    let e = err(&main);
    assert!(
        e.contains(&format!("{a}:3:")) && e.contains(&format!("include cycle: {m} → {a} → {m}")),
        "{e}"
    );
    d.write("a.xml", "<mujoco><include file=\"nope.xml\"/></mujoco>");
    let e = err(&main);
    assert!(
        e.starts_with(&format!("{a}:1:")) && e.contains("cannot open included file 'nope.xml'"),
        "{e}"
    );
    d.write("a.xml", "<mujoco/>");
    assert!(err(&main).contains("included file 'a.xml' is empty"));
    d.write("a.xml", "<mujoco><option/></mujoco>");
    d.write(
        "main.xml",
        "<mujoco>\n  <include file=\"a.xml\"/>\n  <include file=\"a.xml\"/>\n</mujoco>",
    );
    let e = err(&main);
    assert!(
        e.starts_with(&format!("{m}:3:")) && e.contains("already included"),
        "{e}"
    );
    d.write("main.xml", "<mujoco><include/></mujoco>");
    assert!(err(&main).contains("required attribute 'file' is missing"));
    // A chain of 40 files: main + 16 nested includes load, the 17th (in c15.xml) is refused.
    for k in 0..40 {
        d.write(
            &format!("c{k}.xml"),
            &format!("<mujoco><include file=\"c{}.xml\"/></mujoco>", k + 1),
        );
    }
    d.write("main.xml", "<mujoco><include file=\"c0.xml\"/></mujoco>");
    let e = err(&main);
    assert!(
        e.contains("c15.xml:1:") && e.contains("includes nested deeper than 16 files"),
        "{e}"
    );
    let e = load_str(
        "<mujoco><include file=\"x.xml\"/></mujoco>",
        "text",
        &d.0,
        &LoadOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, MjcfError::Invalid { .. }) && e.to_string().starts_with("text:1:"),
        "{e}"
    );
}
