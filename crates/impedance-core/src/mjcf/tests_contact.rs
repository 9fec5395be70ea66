//! Contact parameters as MuJoCo 4.0.1 compiles them: geom `condim`/`friction`/`solmix`/`solref`/`solimp`/
//! `margin`/`gap`/`priority` (own over default classes, vectors written component by component), `<pair>`s with
//! the pair defaults (never the geoms'), swapped and sorted by body signature, `<exclude>`s, the `<option>`
//! contact settings and flags, and each refusal naming its file, line and attribute. Expected numbers marked
//! "MuJoCo" were printed by MuJoCo 4.0.1's compiler (Python bindings) for the same XML.

use super::{LoadOptions, Loaded, MjcfError, load_str};
use crate::Model;
use crate::model::{Condim, Cone, ContactOptions, GeomContact, body_pair_signature};
use std::path::Path;

fn loaded(xml: &str) -> Loaded {
    match load_str(xml, "contact.xml", Path::new("."), &LoadOptions::default()) {
        Ok(l) => l,
        Err(e) => panic!("{e}"),
    }
}

fn load(xml: &str) -> Model {
    loaded(xml).model
}

/// The error's (line, element, attribute, message).
fn refused(xml: &str) -> (u32, String, Option<String>, String) {
    match load_str(xml, "contact.xml", Path::new("."), &LoadOptions::default()) {
        Ok(_) => panic!("loaded, expected an error"),
        Err(MjcfError::Invalid { at, message }) => {
            assert_eq!(at.file, "contact.xml");
            (at.line, at.element, at.attribute, message)
        }
        Err(e) => panic!("expected Invalid, got {e}"),
    }
}

fn warned(xml: &str, fragment: &str) -> bool {
    loaded(xml).warnings.iter().any(|w| w.message.contains(fragment))
}

/// Two free bodies `a` (geoms `ga`, `ga2`) and `b` (geom `gb`, and its child `c` with geom `gc`), a floor in the
/// world; `geom` is added to `ga`'s attributes, `contact` is the `<contact>` section's content.
fn scene(defaults: &str, geom: &str, contact: &str) -> String {
    format!(
        r#"<mujoco>
<default>{defaults}</default>
<worldbody>
  <geom name="floor" type="plane" size="1 1 1"/>
  <body name="a"><freejoint/><geom name="ga" size=".1" {geom}/><geom name="ga2" size=".1"/></body>
  <body name="b"><freejoint/><geom name="gb" size=".1"/>
    <body name="c"><joint/><geom name="gc" size=".1"/></body></body>
</worldbody>
<contact>
{contact}
</contact>
</mujoco>"#
    )
}

#[test]
fn a_plain_geom_has_mujoco_s_contact_defaults_and_so_do_the_options() {
    let m = load(&scene("", "", ""));
    for g in &m.geoms {
        assert_eq!(g.contact, GeomContact::default());
    }
    let d = GeomContact::default();
    assert_eq!(
        (
            d.condim, d.friction, d.solmix, d.solref, d.solimp, d.margin_m, d.gap_m, d.priority
        ),
        (
            Condim::Three,
            [1.0, 0.005, 0.0001],
            1.0,
            [0.02, 1.0],
            [0.9, 0.95, 0.001, 0.5, 2.0],
            0.0,
            0.0,
            0
        )
    );
    // MuJoCo 4.0.1: cone 0, impratio 1, o_margin 0, o_solref 0.02 1, o_solimp 0.9 0.95 0.001 0.5 2,
    // o_friction 1 1 0.005 0.0001 0.0001, ccd_iterations 35, ccd_tolerance 1e-6, no flag set (multiccd on)
    let o = &m.opt.contact;
    assert_eq!(*o, ContactOptions::default());
    assert_eq!((o.cone, o.impratio, o.o_margin_m), (Cone::Pyramidal, 1.0, 0.0));
    assert_eq!(o.o_friction, [1.0, 1.0, 0.005, 0.0001, 0.0001]);
    assert_eq!((o.ccd_iterations, o.ccd_tolerance), (35, 1e-6));
    assert!(o.filterparent_enabled && !o.override_enabled && o.multiccd_enabled);
    assert!(m.pairs.is_empty() && m.excludes.is_empty());
}

#[test]
fn geom_attributes_are_read_and_short_vectors_keep_the_defaults() {
    let m = load(&scene(
        "",
        r#"condim="6" friction="0.5" solmix="3" solref="0.1" solimp="0.5 0.6" margin="0.1" gap="0.05" priority="-3""#,
        "",
    ));
    let c = &m.geoms[1].contact;
    // MuJoCo: condim 6, friction [0.5 0.005 0.0001], solref [0.1 1], solimp [0.5 0.6 0.001 0.5 2]
    assert_eq!(c.condim, Condim::Six);
    assert_eq!(c.friction, [0.5, 0.005, 0.0001]);
    assert_eq!(c.solmix, 3.0);
    assert_eq!(c.solref, [0.1, 1.0]);
    assert_eq!(c.solimp, [0.5, 0.6, 0.001, 0.5, 2.0]);
    assert_eq!((c.margin_m, c.gap_m, c.priority), (0.1, 0.05, -3));
    for (d, condim) in [
        (1, Condim::One),
        (3, Condim::Three),
        (4, Condim::Four),
        (6, Condim::Six),
    ] {
        let m = load(&scene("", &format!(r#"condim="{d}""#), ""));
        assert_eq!(m.geoms[1].contact.condim, condim);
        assert_eq!(condim.dim(), d as usize);
    }
}

#[test]
fn default_classes_write_vectors_component_by_component_as_mujoco_reads_them() {
    // MuJoCo: [0.1 0.8 0.9], solimp [0.6 0.2 0.3 0.4 0.5], solref [0.05 0.4]
    let m = load(&scene(
        r#"<geom friction="0.7 0.8 0.9" solimp="0.1 0.2 0.3 0.4 0.5" solref="0.3 0.4" condim="4" priority="2"/>"#,
        r#"friction="0.1" solimp="0.6" solref="0.05""#,
        "",
    ));
    let c = &m.geoms[1].contact;
    assert_eq!(c.friction, [0.1, 0.8, 0.9]);
    assert_eq!(c.solimp, [0.6, 0.2, 0.3, 0.4, 0.5]);
    assert_eq!(c.solref, [0.05, 0.4]);
    assert_eq!((c.condim, c.priority), (Condim::Four, 2));
    // the other geoms take the main class whole
    assert_eq!(m.geoms[2].contact.friction, [0.7, 0.8, 0.9]);
    // a nested class over its parent, then the element: MuJoCo [0.2 0.8 0.9] and [0.3 0.4 0.9]
    let nested = r#"<geom friction="0.7 0.8 0.9"/><default class="x"><geom friction="0.2"/></default>"#;
    assert_eq!(
        load(&scene(nested, r#"class="x""#, "")).geoms[1].contact.friction,
        [0.2, 0.8, 0.9]
    );
    assert_eq!(
        load(&scene(nested, r#"class="x" friction="0.3 0.4""#, "")).geoms[1]
            .contact
            .friction,
        [0.3, 0.4, 0.9]
    );
    // a childclass applies too
    let m = load(
        r#"<mujoco><default><default class="soft"><geom solref="0.5" margin="0.2" gap="0.1" solmix="0.5"/></default></default>
<worldbody><body childclass="soft"><freejoint/><geom size=".1"/></body></worldbody></mujoco>"#,
    );
    let c = &m.geoms[0].contact;
    assert_eq!((c.solref, c.margin_m, c.gap_m, c.solmix), ([0.5, 1.0], 0.2, 0.1, 0.5));
}

#[test]
fn two_top_level_defaults_and_decreasing_counts_layer_as_in_mujoco() {
    // MuJoCo: a second top-level <default> writes over the first: [0.1 0.8 0.9]
    let m = load(
        r#"<mujoco><default><geom friction="0.7 0.8 0.9"/></default><default><geom friction="0.1"/></default>
<worldbody><geom size="1"/></worldbody></mujoco>"#,
    );
    assert_eq!(m.geoms[0].contact.friction, [0.1, 0.8, 0.9]);
    // three, four and five numbers hidden by later ones, then fewer and fewer
    let m = load(
        r#"<mujoco><default><geom solimp="0.1 0.2 0.3"/></default><default><geom solimp="1 2 3 4 5"/>
<default class="x"><geom solimp="0.6 0.7 0.8"/><default class="y"><geom solimp="0.9 0.95"/></default></default></default>
<worldbody><geom class="y" size="1" solimp="0.5"/></worldbody></mujoco>"#,
    );
    assert_eq!(m.geoms[0].contact.solimp, [0.5, 0.95, 0.8, 4.0, 5.0]);
    // many layers of one number: the newest alone shows, whatever their count
    let many: String = (0..2000)
        .map(|k| format!(r#"<default><geom friction="{}"/></default>"#, k as f64 / 10000.0))
        .collect();
    let m = load(&format!(
        "<mujoco>{many}<worldbody><geom size=\"1\"/></worldbody></mujoco>"
    ));
    assert_eq!(m.geoms[0].contact.friction, [0.1999, 0.005, 0.0001]);
}

#[test]
fn joint_solref_and_solimp_are_written_over_the_class_values_too() {
    // MuJoCo: jnt_solref [[0.05 2] [0.1 2]], jnt_solimp [[0.6 0.7 0.3 0.4 0.5] [0.8 0.9 0.3 0.4 0.5]]
    let m = load(
        r#"<mujoco><default><joint solreflimit="0.1 2" solimplimit="0.1 0.2 0.3 0.4 0.5"/>
<default class="c"><joint solimplimit="0.7"/></default></default>
<worldbody><body><joint solreflimit="0.05" solimplimit="0.6 0.7"/><geom size="1"/></body>
<body><joint class="c" solimplimit="0.8 0.9"/><geom size="1"/></body></worldbody></mujoco>"#,
    );
    assert_eq!(m.joints[0].solref_limit, [0.05, 2.0]);
    assert_eq!(m.joints[1].solref_limit, [0.1, 2.0]);
    assert_eq!(m.joints[0].solimp_limit, [0.6, 0.7, 0.3, 0.4, 0.5]);
    assert_eq!(m.joints[1].solimp_limit, [0.8, 0.9, 0.3, 0.4, 0.5]);
}

#[test]
fn a_pair_takes_the_pair_defaults_never_the_geoms_parameters() {
    // MuJoCo 4.0.1: the geoms' condim, friction, solref, margin, priority do not reach the pair
    let m = load(&scene(
        "",
        r#"condim="1" friction="0.3 0.1 0" priority="1" margin="0.2" gap="0.1" solref="0.5 0.5" solmix="3""#,
        r#"<pair geom1="ga" geom2="gb"/>"#,
    ));
    let p = &m.pairs[0];
    assert_eq!((p.geom1, p.geom2, p.condim), (1, 3, Condim::Three));
    assert_eq!(p.friction, [1.0, 1.0, 0.005, 0.0001, 0.0001]);
    assert_eq!((p.solref, p.solreffriction), ([0.02, 1.0], [0.0, 0.0]));
    assert_eq!(p.solimp, [0.9, 0.95, 0.001, 0.5, 2.0]);
    assert_eq!((p.margin_m, p.gap_m), (0.0, 0.0));
    assert_eq!(p.name, "");
}

#[test]
fn pair_attributes_and_pair_defaults_are_read() {
    let m = load(&scene(
        "",
        "",
        r#"<pair name="all" geom1="ga" geom2="gb" condim="6" friction="0.1 0.2 0.3 0.4 0.5" solref="0.5 0.6"
              solreffriction="0.7 0.8" solimp="0.1 0.2 0.3 0.4 0.5" margin="0.3" gap="0.02"/>
           <pair geom1="ga" geom2="gb" friction="0.1" solreffriction="0.1" solimp="0.1 0.2" solref="0.1"/>"#,
    ));
    let p = &m.pairs[0];
    assert_eq!((p.name.as_str(), p.condim), ("all", Condim::Six));
    assert_eq!(p.friction, [0.1, 0.2, 0.3, 0.4, 0.5]);
    assert_eq!((p.solref, p.solreffriction), ([0.5, 0.6], [0.7, 0.8]));
    assert_eq!(p.solimp, [0.1, 0.2, 0.3, 0.4, 0.5]);
    assert_eq!((p.margin_m, p.gap_m), (0.3, 0.02));
    // MuJoCo: [0.1 1 0.005 0.0001 0.0001], solreffriction [0.1 0], solimp [0.1 0.2 0.001 0.5 2], solref [0.1 1]
    let q = &m.pairs[1];
    assert_eq!(q.friction, [0.1, 1.0, 0.005, 0.0001, 0.0001]);
    assert_eq!((q.solreffriction, q.solref), ([0.1, 0.0], [0.1, 1.0]));
    assert_eq!(q.solimp, [0.1, 0.2, 0.001, 0.5, 2.0]);
    // <default><pair>: the main class for a pair without `class`, a named class over it (MuJoCo: both condim 1,
    // friction [0.7 1 0.005 0.0001 0.0001]; the second margin 0.4 and solreffriction [0.1 0.2])
    let m = load(&scene(
        r#"<pair condim="1" friction="0.7"/><default class="x"><pair margin="0.4" solreffriction="0.1 0.2"/></default>"#,
        "",
        r#"<pair geom1="ga" geom2="gb"/><pair class="x" geom1="ga" geom2="gc"/>"#,
    ));
    for p in &m.pairs {
        assert_eq!(p.condim, Condim::One);
        assert_eq!(p.friction, [0.7, 1.0, 0.005, 0.0001, 0.0001]);
    }
    assert_eq!((m.pairs[0].margin_m, m.pairs[0].solreffriction), (0.0, [0.0, 0.0]));
    assert_eq!((m.pairs[1].margin_m, m.pairs[1].solreffriction), (0.4, [0.1, 0.2]));
}

#[test]
fn pairs_are_swapped_by_body_and_sorted_stably_by_signature() {
    // MuJoCo: geom1 [1 0 0 0], geom2 [0 1 2 2], margins [3 4 1 2], signatures [65537 65537 65538 65538]:
    // no swap inside one body, geoms swapped so that geom1's body comes first, file order among equals
    let m = load(&scene(
        "",
        "",
        r#"<pair geom1="gb" geom2="ga" margin="1"/><pair geom1="ga" geom2="gb" margin="2"/>
           <pair geom1="ga2" geom2="ga" margin="3"/><pair geom1="ga" geom2="ga2" margin="4"/>"#,
    ));
    let g: Vec<(usize, usize)> = m.pairs.iter().map(|p| (p.geom1, p.geom2)).collect();
    assert_eq!(g, [(2, 1), (1, 2), (1, 3), (1, 3)]);
    let margins: Vec<f64> = m.pairs.iter().map(|p| p.margin_m).collect();
    assert_eq!(margins, [3.0, 4.0, 1.0, 2.0]);
    let sig: Vec<u32> = m
        .pairs
        .iter()
        .map(|p| body_pair_signature(m.geoms[p.geom1].body, m.geoms[p.geom2].body))
        .collect();
    assert_eq!(sig, [65537, 65537, 65538, 65538]);
    // the world's floor sorts first (signature 2), and a pair of the floor with itself warns
    let l = loaded(&scene(
        "",
        "",
        r#"<pair geom1="gc" geom2="ga"/><pair geom1="gb" geom2="floor"/><pair geom1="ga" geom2="ga"/>"#,
    ));
    let g: Vec<(usize, usize)> = l.model.pairs.iter().map(|p| (p.geom1, p.geom2)).collect();
    assert_eq!(g, [(0, 3), (1, 1), (1, 4)]);
    assert!(
        l.warnings
            .iter()
            .any(|w| w.message.contains("geom 'ga' collide with itself") && w.line == 10)
    );
}

#[test]
fn excludes_are_ordered_by_body_and_sorted_stably() {
    // MuJoCo: signatures [2 65538 65538 65539] (world-b, then a-b in file order, then a-c)
    let l = loaded(&scene(
        "",
        "",
        r#"<exclude name="ac" body1="c" body2="a"/><exclude name="ba" body1="b" body2="a"/>
           <exclude name="ab" body1="a" body2="b"/><exclude body1="world" body2="b"/>"#,
    ));
    let x: Vec<(&str, usize, usize)> = l
        .model
        .excludes
        .iter()
        .map(|x| (x.name.as_str(), x.body1, x.body2))
        .collect();
    assert_eq!(x, [("", 0, 2), ("ba", 1, 2), ("ab", 1, 2), ("ac", 1, 3)]);
    // a body excluded from itself is accepted (as in MuJoCo, signature 65537) with a warning
    let l = loaded(&scene("", "", r#"<exclude body1="a" body2="a"/>"#));
    assert_eq!((l.model.excludes[0].body1, l.model.excludes[0].body2), (1, 1));
    assert!(
        l.warnings
            .iter()
            .any(|w| w.message.contains("from contacts with itself"))
    );
}

#[test]
fn option_contact_settings_and_flags_are_read() {
    let m = load(
        r#"<mujoco><option cone="elliptic" impratio="10" o_margin="0.01" o_solref="0.1" o_solimp="0.1 0.2"
        o_friction="0.1" ccd_iterations="100" ccd_tolerance="1e-3">
        <flag override="enable" filterparent="disable" multiccd="disable"/></option>
        <worldbody><geom size="1"/></worldbody></mujoco>"#,
    );
    let o = &m.opt.contact;
    assert_eq!((o.cone, o.impratio, o.o_margin_m), (Cone::Elliptic, 10.0, 0.01));
    // MuJoCo: o_solref [0.1 1], o_solimp [0.1 0.2 0.001 0.5 2], o_friction [0.1 1 0.005 0.0001 0.0001]
    assert_eq!(o.o_solref, [0.1, 1.0]);
    assert_eq!(o.o_solimp, [0.1, 0.2, 0.001, 0.5, 2.0]);
    assert_eq!(o.o_friction, [0.1, 1.0, 0.005, 0.0001, 0.0001]);
    assert_eq!((o.ccd_iterations, o.ccd_tolerance), (100, 1e-3));
    assert!(o.override_enabled && !o.filterparent_enabled && !o.multiccd_enabled);
    // two <option>s: the second writes over the first's numbers
    let m = load(
        r#"<mujoco><option o_friction="0.1 0.2 0.3 0.4 0.5"/><option o_friction="0.9"/>
        <worldbody/></mujoco>"#,
    );
    assert_eq!(m.opt.contact.o_friction, [0.9, 0.2, 0.3, 0.4, 0.5]);
}

#[test]
fn nativeccd_off_and_noslip_warn_and_load() {
    let xml = |opt: &str| format!("<mujoco><option {opt}/><worldbody/></mujoco>");
    assert!(warned(
        &xml(r#"><flag nativeccd="disable"/></option><option"#),
        "only MuJoCo's native convex collider is implemented"
    ));
    assert!(warned(
        &xml(r#"noslip_iterations="3""#),
        "no-slip solver is not implemented"
    ));
    let quiet = loaded(&xml(r#"noslip_iterations="0""#));
    assert!(
        quiet.warnings.iter().all(|w| !w.message.contains("noslip")),
        "{:?}",
        quiet.warnings
    );
    // the other enable flags of MuJoCo 4.0.1 are known (warned as unsupported, not as unknown)
    for flag in ["diagexact", "speculative", "sleep"] {
        let w = loaded(&xml(&format!(r#"><flag {flag}="enable"/></option><option"#))).warnings;
        assert!(
            w.iter().any(|w| w.message.contains("is not supported")),
            "{flag}: {w:?}"
        );
    }
}

#[test]
fn negative_solmix_and_a_pair_within_one_body_warn_and_load() {
    let l = loaded(&scene("", r#"solmix="-1""#, r#"<pair geom1="ga" geom2="ga2"/>"#));
    assert_eq!(l.model.geoms[1].contact.solmix, -1.0);
    let msgs: Vec<&str> = l.warnings.iter().map(|w| w.message.as_str()).collect();
    assert!(
        msgs.iter().any(|m| m.contains("negative solmix -1 weighs as 0")),
        "{msgs:?}"
    );
    assert!(msgs.iter().any(|m| m.contains("are both on body 'a'")), "{msgs:?}");
    let l = loaded(&scene("", "", r#"<bogus/>"#));
    assert!(
        l.warnings
            .iter()
            .any(|w| w.message.contains("unknown element <bogus> in <contact>"))
    );
}

#[test]
fn discardvisual_keeps_a_visual_geom_a_pair_names() {
    // MuJoCo 4.0.1: ngeom 4 (gv kept), pair geom1 2 (gv), geom2 3
    let m = load(
        r#"<mujoco><compiler discardvisual="true"/><worldbody><geom name="floor" type="plane" size="1 1 1"/>
<body name="a"><freejoint/><geom name="ga" size="1"/><geom name="gv" size="1" contype="0" conaffinity="0"/>
<geom size="1" contype="0" conaffinity="0"/></body>
<body name="b"><freejoint/><geom name="gb" size="1"/></body></worldbody>
<contact><pair geom1="gv" geom2="gb"/></contact></mujoco>"#,
    );
    assert_eq!(m.geoms.len(), 4);
    assert_eq!((m.pairs[0].geom1, m.pairs[0].geom2), (2, 3));
}

#[test]
fn each_bad_value_is_refused_where_it_was_written() {
    type Case<'s> = (&'s str, &'s str, &'s str, u32, &'s str, Option<&'s str>, &'s str);
    let cases: [Case; 22] = [
        (
            "",
            r#"condim="2""#,
            "",
            5,
            "geom",
            Some("condim"),
            "condim must be 1, 3, 4 or 6, got 2",
        ),
        (
            "",
            r#"condim="3.5""#,
            "",
            5,
            "geom",
            Some("condim"),
            "'3.5' is not an integer",
        ),
        (
            "",
            r#"friction="0.5 -0.1""#,
            "",
            5,
            "geom",
            Some("friction"),
            "friction must be non-negative, number 2 is -0.1",
        ),
        (
            "",
            r#"friction="1 2 3 4""#,
            "",
            5,
            "geom",
            Some("friction"),
            "expected 1 to 3 numbers",
        ),
        (
            "",
            r#"friction="nan""#,
            "",
            5,
            "geom",
            Some("friction"),
            "'nan' is not a finite number",
        ),
        (
            "",
            r#"margin="-0.1""#,
            "",
            5,
            "geom",
            Some("margin"),
            "margin must be non-negative, got -0.1",
        ),
        (
            "",
            r#"gap="-1""#,
            "",
            5,
            "geom",
            Some("gap"),
            "gap must be non-negative",
        ),
        (
            "",
            r#"solimp="1 2 3 4 5 6""#,
            "",
            5,
            "geom",
            Some("solimp"),
            "expected 1 to 5 numbers",
        ),
        (
            "",
            r#"solref="inf""#,
            "",
            5,
            "geom",
            Some("solref"),
            "not a finite number",
        ),
        (
            "",
            r#"priority="1.5""#,
            "",
            5,
            "geom",
            Some("priority"),
            "'1.5' is not an integer",
        ),
        (
            "",
            r#"solmix="x""#,
            "",
            5,
            "geom",
            Some("solmix"),
            "'x' is not a number",
        ),
        // a class value is refused at the class, naming it
        (
            r#"<geom friction="-1"/>"#,
            "",
            "",
            2,
            "geom",
            Some("friction"),
            "(inherited from default class 'main')",
        ),
        (
            "",
            "",
            r#"<pair geom1="ga" geom2="zz"/>"#,
            10,
            "pair",
            Some("geom2"),
            "unknown geom 'zz'",
        ),
        (
            "",
            "",
            r#"<pair geom1="ga"/>"#,
            10,
            "pair",
            None,
            "missing required attribute 'geom2'",
        ),
        (
            "",
            "",
            r#"<pair geom1="" geom2="ga"/>"#,
            10,
            "pair",
            Some("geom1"),
            "unknown geom ''",
        ),
        (
            "",
            "",
            r#"<pair geom1="ga" geom2="gb" condim="5"/>"#,
            10,
            "pair",
            Some("condim"),
            "condim must be 1, 3, 4 or 6",
        ),
        (
            "",
            "",
            r#"<pair geom1="ga" geom2="gb" friction="1 1 1 1 -1"/>"#,
            10,
            "pair",
            Some("friction"),
            "number 5 is -1",
        ),
        (
            "",
            "",
            r#"<pair geom1="ga" geom2="gb" margin="-1"/>"#,
            10,
            "pair",
            Some("margin"),
            "must be non-negative",
        ),
        (
            r#"<pair condim="2"/>"#,
            "",
            r#"<pair geom1="ga" geom2="gb"/>"#,
            2,
            "pair",
            Some("condim"),
            "(inherited from default class 'main')",
        ),
        (
            "",
            "",
            "<exclude body1=\"a\" body2=\"zz\"/>",
            10,
            "exclude",
            Some("body2"),
            "unknown body 'zz'",
        ),
        (
            "",
            "",
            "<exclude body2=\"a\"/>",
            10,
            "exclude",
            None,
            "missing required attribute 'body1'",
        ),
        (
            "",
            "",
            "<pair name=\"p\" geom1=\"ga\" geom2=\"gb\"/>\n<pair name=\"p\" geom1=\"ga\" geom2=\"gc\"/>",
            11,
            "pair",
            Some("name"),
            "duplicate pair name 'p'",
        ),
    ];
    for (defaults, geom, contact, line, element, attribute, fragment) in cases {
        let (l, el, attr, message) = refused(&scene(defaults, geom, contact));
        let what = format!("{defaults} {geom} {contact}: line {l} <{el}> {attr:?}: {message}");
        assert_eq!((l, el.as_str(), attr.as_deref()), (line, element, attribute), "{what}");
        assert!(message.contains(fragment), "{what}");
    }
}

#[test]
fn bad_option_values_are_refused() {
    let cases = [
        (
            r#"cone="Elliptic""#,
            "cone",
            "'Elliptic' is not one of pyramidal, elliptic",
        ),
        (r#"impratio="0""#, "impratio", "impratio must be positive, got 0"),
        (r#"impratio="-1""#, "impratio", "impratio must be positive"),
        (r#"o_margin="-1""#, "o_margin", "o_margin must be non-negative"),
        (r#"o_solref="1 2 3""#, "o_solref", "expected 1 to 2 numbers"),
        (r#"o_friction="1 1 -1""#, "o_friction", "number 3 is -1"),
        (r#"o_solimp="nan""#, "o_solimp", "not a finite number"),
        (
            r#"ccd_iterations="-1""#,
            "ccd_iterations",
            "must be a non-negative integer, got -1",
        ),
        (r#"ccd_iterations="1.5""#, "ccd_iterations", "not an integer"),
        (r#"ccd_tolerance="-1e-6""#, "ccd_tolerance", "must be non-negative"),
        (r#"noslip_iterations="x""#, "noslip_iterations", "not an integer"),
    ];
    for (opt, attr, fragment) in cases {
        let (line, el, a, message) = refused(&format!("<mujoco>\n<option {opt}/><worldbody/></mujoco>"));
        assert_eq!(
            (line, el.as_str(), a.as_deref()),
            (2, "option", Some(attr)),
            "{opt}: {message}"
        );
        assert!(message.contains(fragment), "{opt}: {message}");
    }
    let (line, el, a, message) = refused("<mujoco>\n<option><flag override=\"on\"/></option><worldbody/></mujoco>");
    assert_eq!((line, el.as_str(), a.as_deref()), (2, "flag", Some("override")));
    assert!(message.contains("'on' is not one of disable, enable"), "{message}");
}

#[test]
fn bodies_are_bounded_as_in_mujoco() {
    let bodies = |n: usize| -> String {
        let b: String = (0..n).map(|_| "<body/>").collect();
        format!("<mujoco><worldbody>\n{b}</worldbody></mujoco>")
    };
    // the world and 65,532 bodies: 65,533, MuJoCo's largest model
    assert_eq!(load(&bodies(65_532)).bodies.len(), 65_533);
    let (line, el, attr, message) = refused(&bodies(65_533));
    assert_eq!((line, el.as_str(), attr), (2, "body", None));
    assert!(message.contains("at most 65533 bodies"), "{message}");
}
