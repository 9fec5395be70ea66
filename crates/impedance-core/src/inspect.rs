//! A model's numbers at given states, for people debugging a model and for comparison with other tools
//! (`impedance-lab inspect MODEL.xml [--state STATES.json] --json`).
//!
//! Input ([`parse_states`]): `{"states": [{"qpos": [...], "qvel": [...]}, ...]}` in MuJoCo's qpos/qvel order;
//! without a file, one state at `qpos0` at rest ([`default_states`]). Output ([`inspect`]): one [`Report`], the
//! same quantities MuJoCo holds after `mj_forward` — `mj_fullM` (M, armature included), `qfrc_bias`,
//! `qfrc_passive`, `xpos`, `site_xpos`, `ten_length`, the contacts (`d->contact`: geoms, `dist`, `pos`,
//! `frame` with the normal first, and `mj_contactForce`), `efc_force`, `qfrc_constraint`, `sensordata` and
//! `cfrc_ext` — with the model's joints, bodies, sites, tendons and sensors in MuJoCo's order (world body
//! first).

use crate::Model;
use crate::dynamics::{Engine, forward};
use serde::{Deserialize, Serialize};

/// The most states one file may hold (each is computed and printed: nv² + … numbers).
pub const MAX_STATES: usize = 10_000;

/// One state: positions (nq) and velocities (nv) in MuJoCo's order.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct State {
    pub qpos: Vec<f64>,
    pub qvel: Vec<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StatesFile {
    states: Vec<State>,
}

/// Why a states file was refused; each message starts with the file.
#[derive(Debug, thiserror::Error)]
pub enum StatesError {
    #[error("{file}: {path}: {message}")]
    Json {
        file: String,
        path: String,
        message: String,
    },
    #[error("{file}: {count} states, more than the {MAX_STATES} one file may hold")]
    TooMany { file: String, count: usize },
    #[error("{file}: states[{index}].{field}: {found} numbers, the model's {what} is {expected}")]
    Length {
        file: String,
        index: usize,
        field: &'static str,
        found: usize,
        what: &'static str,
        expected: usize,
    },
    #[error("{file}: states[{index}].{field}[{at}] is not a finite number")]
    NotFinite {
        file: String,
        index: usize,
        field: &'static str,
        at: usize,
    },
    #[error("{file}: the file holds no states")]
    Empty { file: String },
    /// The report's dense M (nv × nv per state) would be larger than [`crate::model::MAX_DENSE_ENTRIES`].
    #[error(
        "{model}: nv = {nv}, so each state's dense M has {entries} entries, more than the {limit} that `inspect` \
         prints (it writes M whole)"
    )]
    TooLarge {
        model: String,
        nv: usize,
        entries: u128,
        limit: usize,
    },
}

/// Refuse a model whose dense M (nv × nv, [`StateNumbers::mass_matrix`]) is larger than
/// [`crate::model::MAX_DENSE_ENTRIES`], before anything is allocated.
pub fn check_size(model: &Model) -> Result<(), StatesError> {
    let entries = (model.nv as u128) * (model.nv as u128);
    let limit = crate::model::MAX_DENSE_ENTRIES;
    if entries > limit as u128 {
        return Err(StatesError::TooLarge {
            model: model.name.clone(),
            nv: model.nv,
            entries,
            limit,
        });
    }
    Ok(())
}

/// The default input: one state at `qpos0`, at rest.
pub fn default_states(model: &Model) -> Vec<State> {
    vec![State {
        qpos: model.qpos0(),
        qvel: vec![0.0; model.nv],
    }]
}

/// Parse a states file's text (`file` names it in messages) and check every state against the model: nq
/// positions, nv velocities, all finite, at most [`MAX_STATES`].
pub fn parse_states(text: &str, file: &str, model: &Model) -> Result<Vec<State>, StatesError> {
    check_size(model)?;
    let mut de = serde_json::Deserializer::from_str(text);
    let parsed: StatesFile = serde_path_to_error::deserialize(&mut de).map_err(|e| StatesError::Json {
        file: file.to_string(),
        path: e.path().to_string(),
        message: e.inner().to_string(),
    })?;
    let states = parsed.states;
    if states.is_empty() {
        return Err(StatesError::Empty { file: file.into() });
    }
    if states.len() > MAX_STATES {
        return Err(StatesError::TooMany {
            file: file.into(),
            count: states.len(),
        });
    }
    for (index, s) in states.iter().enumerate() {
        for (field, values, what, expected) in [("qpos", &s.qpos, "nq", model.nq), ("qvel", &s.qvel, "nv", model.nv)] {
            if values.len() != expected {
                return Err(StatesError::Length {
                    file: file.into(),
                    index,
                    field,
                    found: values.len(),
                    what,
                    expected,
                });
            }
            if let Some(at) = values.iter().position(|v| !v.is_finite()) {
                return Err(StatesError::NotFinite {
                    file: file.into(),
                    index,
                    field,
                    at,
                });
            }
        }
    }
    Ok(states)
}

/// A joint as the report lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct JointEntry {
    pub name: String,
    /// `hinge`, `slide`, `ball` or `free` (MuJoCo's names).
    #[serde(rename = "type")]
    pub kind: &'static str,
    pub qpos_adr: usize,
    pub dof_adr: usize,
}

/// A geom as a contact names it: its name, or its index when it has none.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum GeomRef {
    Name(String),
    Index(usize),
}

impl GeomRef {
    fn of(model: &Model, g: usize) -> GeomRef {
        match &model.geoms[g].name {
            Some(n) if !n.is_empty() => GeomRef::Name(n.clone()),
            _ => GeomRef::Index(g),
        }
    }
}

/// One contact of a state (MuJoCo's `mjContact` and `mj_contactForce`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactEntry {
    pub geom1: GeomRef,
    pub geom2: GeomRef,
    /// Signed distance (m), negative in penetration.
    pub dist: f64,
    pub pos: [f64; 3],
    /// The contact frame, row-major: the normal (from geom1 to geom2), then the two tangents.
    pub frame: [f64; 9],
    /// Force and torque in the contact frame (normal, tangents; torsion, rolling), zero for a contact without
    /// constraint rows.
    pub force: [f64; 6],
}

/// A sensor as the report lists it: name, MuJoCo type name, address and dimension in `sensordata`, and
/// whether this engine computes it (else its values are null).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensorEntry {
    pub name: String,
    #[serde(rename = "type")]
    pub kind: String,
    pub adr: usize,
    pub dim: usize,
    pub computed: bool,
}

/// The model's numbers at one state.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StateNumbers {
    /// Dense joint-space inertia, nv rows of nv (`mj_fullM`).
    #[serde(rename = "M")]
    pub mass_matrix: Vec<Vec<f64>>,
    pub qfrc_bias: Vec<f64>,
    pub qfrc_passive: Vec<f64>,
    /// World position of each body's frame (m), world first.
    pub xpos: Vec<[f64; 3]>,
    pub site_xpos: Vec<[f64; 3]>,
    pub ten_length: Vec<f64>,
    /// The contacts, in MuJoCo's order.
    pub contacts: Vec<ContactEntry>,
    /// Force of each constraint row (equality, friction loss, limits, contacts: MuJoCo's `efc_force`) and their
    /// generalised force (nv).
    pub efc_force: Vec<f64>,
    pub qfrc_constraint: Vec<f64>,
    /// Sensor values (`nsensordata`; null for the sensors this engine does not compute).
    pub sensordata: Vec<f64>,
    /// External wrench on each body (MuJoCo's `cfrc_ext` after `mj_rnePostConstraint`: torque about the subtree
    /// centre of mass of the body's root, then force), world first.
    pub cfrc_ext: Vec<[f64; 6]>,
    /// The quantities holding a number that is not finite at this state (JSON writes those as `null`), each
    /// with how many and why: the reason the nulls are there. Absent when every number is finite.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub not_finite: Vec<String>,
}

impl StateNumbers {
    /// [`Self::not_finite`] from the numbers: `"qfrc_bias: 3 of 7 numbers are not finite (NaN or ±inf: the \
    /// state is beyond what the model's dynamics can evaluate in floating point; written as null)"`.
    fn find_not_finite(&mut self, model: &Model) {
        let mut out = Vec::new();
        let mut check = |name: &str, values: &mut dyn Iterator<Item = f64>| {
            let (mut bad, mut all) = (0usize, 0usize);
            for v in values {
                all += 1;
                bad += usize::from(!v.is_finite());
            }
            if bad > 0 {
                out.push(format!(
                    "{name}: {bad} of {all} numbers are not finite (NaN or ±inf: the state is beyond what the \
                     model's dynamics can evaluate in floating point; written as null)"
                ));
            }
        };
        check("M", &mut self.mass_matrix.iter().flatten().copied());
        check("qfrc_bias", &mut self.qfrc_bias.iter().copied());
        check("qfrc_passive", &mut self.qfrc_passive.iter().copied());
        check("xpos", &mut self.xpos.iter().flatten().copied());
        check("site_xpos", &mut self.site_xpos.iter().flatten().copied());
        check("ten_length", &mut self.ten_length.iter().copied());
        check(
            "contacts",
            &mut self
                .contacts
                .iter()
                .flat_map(|c| std::iter::once(c.dist).chain(c.pos).chain(c.frame).chain(c.force)),
        );
        check("efc_force", &mut self.efc_force.iter().copied());
        check("qfrc_constraint", &mut self.qfrc_constraint.iter().copied());
        // the sensors this engine does not compute are NaN by design (and listed as such)
        check(
            "sensordata",
            &mut model
                .sensors
                .iter()
                .filter(|s| !matches!(s.kind, crate::model::SensorKind::Unsupported { .. }))
                .flat_map(|s| self.sensordata[s.range()].iter().copied()),
        );
        check("cfrc_ext", &mut self.cfrc_ext.iter().flatten().copied());
        self.not_finite = out;
    }
}

/// Everything `inspect --json` prints.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    pub model: String,
    pub nq: usize,
    pub nv: usize,
    pub joints: Vec<JointEntry>,
    pub bodies: Vec<String>,
    pub sites: Vec<String>,
    pub tendons: Vec<String>,
    pub sensors: Vec<SensorEntry>,
    pub states: Vec<StateNumbers>,
}

impl Report {
    /// One warning per state whose numbers are not all finite (`state 3: qfrc_bias: …`), for stderr.
    pub fn warnings(&self) -> Vec<String> {
        self.states
            .iter()
            .enumerate()
            .flat_map(|(k, st)| st.not_finite.iter().map(move |w| format!("state {k}: {w}")))
            .collect()
    }

    /// The report for a reader: the sizes, then per state the diagonal of M and the force vectors.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        // `+ 0.0` prints −0 as 0
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{:.6e}", x + 0.0))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let mut s = String::new();
        let _ = writeln!(
            s,
            "model: {}\nnq = {}, nv = {}, joints = {}, bodies = {} (with world), sites = {}, tendons = {}",
            self.model,
            self.nq,
            self.nv,
            self.joints.len(),
            self.bodies.len(),
            self.sites.len(),
            self.tendons.len()
        );
        for (k, st) in self.states.iter().enumerate() {
            let diag: Vec<f64> = st.mass_matrix.iter().enumerate().map(|(i, row)| row[i]).collect();
            let _ = writeln!(s, "state {k}:");
            let _ = writeln!(s, "  diag(M)      {}", list(&diag));
            let _ = writeln!(s, "  qfrc_bias    {}", list(&st.qfrc_bias));
            let _ = writeln!(s, "  qfrc_passive {}", list(&st.qfrc_passive));
            if !st.ten_length.is_empty() {
                let _ = writeln!(s, "  ten_length   {}", list(&st.ten_length));
            }
            if !st.contacts.is_empty() {
                let normal: Vec<f64> = st.contacts.iter().map(|c| c.force[0]).collect();
                let _ = writeln!(
                    s,
                    "  contacts     {} (normal forces {})",
                    st.contacts.len(),
                    list(&normal)
                );
            }
            if !st.sensordata.is_empty() {
                let _ = writeln!(s, "  sensordata   {}", list(&st.sensordata));
            }
            for (name, p) in self.sites.iter().zip(&st.site_xpos) {
                let _ = writeln!(s, "  site {name}: [{:.6}, {:.6}, {:.6}] m", p[0], p[1], p[2]);
            }
        }
        s.push_str(
            "(--json prints every number: M, qfrc_bias, qfrc_passive, xpos, site_xpos, ten_length, contacts, \
             efc_force, qfrc_constraint, sensordata, cfrc_ext)\n",
        );
        s
    }
}

/// The model's numbers at each state, after the forward dynamics at that state with zero controls.
pub fn inspect(model: &Model, states: &[State]) -> Report {
    let mut engine = Engine::new(model.clone());
    let nv = model.nv;
    let mut dense = vec![0.0; nv * nv];
    let numbers = states
        .iter()
        .map(|s| {
            let data = &mut engine.data;
            data.qpos.copy_from_slice(&s.qpos);
            data.qvel.copy_from_slice(&s.qvel);
            data.ctrl.fill(0.0);
            data.clear_instability();
            forward(model, data);
            crate::dynamics::sensor::rne_post_constraint(model, data);
            data.mass_matrix(&mut dense);
            let contacts = data
                .collisions
                .contacts()
                .iter()
                .enumerate()
                .map(|(i, c)| ContactEntry {
                    geom1: GeomRef::of(model, c.geom[0]),
                    geom2: GeomRef::of(model, c.geom[1]),
                    dist: c.dist_m,
                    pos: [c.pos_m.x, c.pos_m.y, c.pos_m.z],
                    frame: std::array::from_fn(|k| c.frame[(k / 3, k % 3)]),
                    force: crate::dynamics::sensor::contact_force(data, i),
                })
                .collect();
            StateNumbers {
                mass_matrix: dense.chunks(nv.max(1)).take(nv).map(<[f64]>::to_vec).collect(),
                qfrc_bias: data.qfrc_bias.clone(),
                qfrc_passive: data.qfrc_passive.clone(),
                xpos: data.xpos.iter().map(|p| [p.x, p.y, p.z]).collect(),
                site_xpos: data.site_xpos.iter().map(|p| [p.x, p.y, p.z]).collect(),
                ten_length: data.ten_length.clone(),
                contacts,
                efc_force: data.efc.force[..data.efc.n].to_vec(),
                qfrc_constraint: data.qfrc_constraint.clone(),
                sensordata: data.sensordata.clone(),
                cfrc_ext: data.cfrc_ext.clone(),
                not_finite: Vec::new(),
            }
        })
        .map(|mut n: StateNumbers| {
            n.find_not_finite(model);
            n
        })
        .collect();
    Report {
        model: model.name.clone(),
        nq: model.nq,
        nv,
        joints: model
            .joints
            .iter()
            .map(|j| JointEntry {
                name: j.name.clone(),
                kind: j.kind.name(),
                qpos_adr: j.qpos_adr,
                dof_adr: j.dof,
            })
            .collect(),
        bodies: model.bodies.iter().map(|b| b.name.clone()).collect(),
        sites: model.sites.iter().map(|s| s.name.clone()).collect(),
        tendons: model.tendons.iter().map(|t| t.name.clone()).collect(),
        sensors: model
            .sensors
            .iter()
            .map(|s| SensorEntry {
                name: s.name.clone(),
                kind: s.kind.tag().to_string(),
                adr: s.adr,
                dim: s.dim,
                computed: !matches!(s.kind, crate::model::SensorKind::Unsupported { .. }),
            })
            .collect(),
        states: numbers,
    }
}

#[cfg(test)]
mod tests {
    //! States files are checked against the model before anything is computed, and the report's M is the
    //! engine's at that state.
    use super::*;
    use crate::dynamics::testmodel::tree_model;

    #[test]
    fn states_are_checked_against_the_model() {
        let model = tree_model();
        let (nq, nv) = (model.nq, model.nv);
        let ok = format!(
            r#"{{"states": [{{"qpos": {:?}, "qvel": {:?}}}]}}"#,
            vec![0.1; nq],
            vec![0.0; nv]
        );
        assert_eq!(parse_states(&ok, "s.json", &model).unwrap().len(), 1);
        let short = format!(r#"{{"states": [{{"qpos": [0.1], "qvel": {:?}}}]}}"#, vec![0.0; nv]);
        let e = parse_states(&short, "s.json", &model).unwrap_err().to_string();
        assert_eq!(e, format!("s.json: states[0].qpos: 1 numbers, the model's nq is {nq}"));
        let e = parse_states(r#"{"states": [{"qpos": "x"}]}"#, "s.json", &model)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.json: states[0].qpos: invalid type: string"), "{e}");
        let e = parse_states(r#"{"states": []}"#, "s.json", &model)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "s.json: the file holds no states");
        let e = parse_states(r#"{"state": []}"#, "s.json", &model)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("s.json: state: unknown field `state`"), "{e}");
    }

    #[test]
    fn report_holds_the_engines_numbers() {
        let model = tree_model();
        let mut states = default_states(&model);
        states[0].qvel[0] = 0.5;
        let report = inspect(&model, &states);
        let mut engine = Engine::new(model.clone());
        engine.data.qvel[0] = 0.5;
        forward(&model, &mut engine.data);
        let mut m = vec![0.0; model.nv * model.nv];
        engine.data.mass_matrix(&mut m);
        let got: Vec<f64> = report.states[0].mass_matrix.concat();
        assert_eq!(got, m);
        assert_eq!(report.states[0].qfrc_bias, engine.data.qfrc_bias);
        assert_eq!(report.bodies.len(), model.bodies.len());
        assert_eq!(report.states[0].xpos.len(), model.bodies.len());
        assert!(report.warnings().is_empty());
    }

    #[test]
    fn a_model_too_large_for_a_dense_m_is_refused_before_anything_is_allocated() {
        let n = 3000;
        let mut xml = String::from("<mujoco model=\"wide\"><worldbody>");
        for _ in 0..n {
            xml.push_str("<body><joint/><geom size=\".01\"/></body>");
        }
        xml.push_str("</worldbody></mujoco>");
        let model = crate::mjcf::load_str(&xml, "wide.xml", std::path::Path::new("."), &Default::default())
            .unwrap()
            .model;
        assert_eq!(model.nv, n);
        let e = check_size(&model).unwrap_err().to_string();
        assert!(e.contains("nv = 3000") && e.contains("9000000 entries"), "{e}");
        assert!(check_size(&tree_model()).is_ok());
        let e = parse_states(r#"{"states": []}"#, "s.json", &model).unwrap_err();
        assert!(matches!(e, StatesError::TooLarge { .. }), "{e}");
    }

    #[test]
    fn contacts_name_their_geoms_or_give_their_index() {
        let xml = r#"<mujoco><worldbody><geom type="plane" size="0 0 1"/>
            <body pos="0 0 0.09"><freejoint/><geom name="ball" size="0.1"/></body></worldbody>
            <sensor><touch site="nowhere"/></sensor></mujoco>"#;
        let e = crate::mjcf::load_str(xml, "t.xml", std::path::Path::new("."), &Default::default()).unwrap_err();
        assert!(e.to_string().contains("unknown site 'nowhere'"), "{e}");
        let xml = xml.replace(r#"<sensor><touch site="nowhere"/></sensor>"#, "");
        let model = crate::mjcf::load_str(&xml, "t.xml", std::path::Path::new("."), &Default::default())
            .unwrap()
            .model;
        let json = serde_json::to_value(inspect(&model, &default_states(&model))).unwrap();
        let c = &json["states"][0]["contacts"][0];
        assert_eq!(c["geom1"], 0, "{c}");
        assert_eq!(c["geom2"], "ball", "{c}");
        assert!(c["force"][0].as_f64().unwrap() > 0.0, "{c}");
        assert_eq!(c["frame"].as_array().unwrap().len(), 9);
        assert!(json["states"][0]["sensordata"].as_array().unwrap().is_empty());
    }

    #[test]
    fn numbers_that_are_not_finite_are_named_with_a_reason() {
        let model = tree_model();
        let mut states = default_states(&model);
        states[0].qvel.fill(1e200);
        let report = inspect(&model, &states);
        let json = serde_json::to_value(&report).unwrap();
        let st = &json["states"][0];
        // the velocity product overflows: the bias forces are infinite or NaN, written as null, and said so
        assert!(st["qfrc_bias"].as_array().unwrap().iter().any(|v| v.is_null()), "{st}");
        let reasons = st["not_finite"].as_array().expect("a not_finite list");
        assert!(
            reasons.iter().any(|r| r.as_str().unwrap().starts_with("qfrc_bias: ")),
            "{reasons:?}"
        );
        assert!(report.warnings()[0].starts_with("state 0: "), "{:?}", report.warnings());
        // a finite state has no such field
        let fine = serde_json::to_value(inspect(&model, &default_states(&model))).unwrap();
        assert!(fine["states"][0].get("not_finite").is_none());
    }
}
