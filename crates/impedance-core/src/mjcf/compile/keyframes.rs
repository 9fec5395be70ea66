//! `<keyframe><key>`: named states of the model (MuJoCo XML reference, "keyframe/key"): `time`, `qpos` (nq
//! numbers, default qpos0), `qvel` (nv, default 0), `ctrl` (nu, default 0); `act`, `mpos`, `mquat` have nothing
//! to set in this engine (no activations, no mocap bodies) and must be empty. Wrong lengths are refused as MuJoCo
//! refuses them.

use crate::mjcf::error::MjcfError;
use crate::mjcf::parse::{AttrVal, Ctx, Node, at};
use crate::model::{Keyframe, Model};

/// Most keyframes a model may declare.
pub(crate) const MAX_KEYFRAMES: usize = 10_000;

/// The keys of every `<keyframe>` section, in file order.
pub(super) fn keyframes<'a>(
    ctx: &mut Ctx<'a>,
    sections: &[Node<'a>],
    model: &Model,
) -> Result<Vec<Keyframe>, MjcfError> {
    let mut out = Vec::new();
    for &section in sections {
        for n in ctx.elements(section) {
            if n.tag_name().name() != "key" {
                ctx.warn(
                    at(n),
                    format!("unknown element <{}> in <keyframe>, ignored", n.tag_name().name()),
                );
                continue;
            }
            if out.len() == MAX_KEYFRAMES {
                return Err(ctx.invalid_node(n, format!("more than {MAX_KEYFRAMES} keyframes")));
            }
            out.push(key(ctx, n, model, out.len())?);
        }
    }
    Ok(out)
}

fn key<'a>(ctx: &mut Ctx<'a>, n: Node<'a>, model: &Model, index: usize) -> Result<Keyframe, MjcfError> {
    let mut k = Keyframe {
        name: String::new(),
        time_s: 0.0,
        qpos: model.qpos0(),
        qvel: vec![0.0; model.nv],
        ctrl: vec![0.0; model.nu()],
    };
    for attr in n.attributes() {
        let a = AttrVal::of(n, attr);
        let exact = |ctx: &Ctx<'a>, len: usize, what: &str| -> Result<Vec<f64>, MjcfError> {
            let v = ctx.floats(&a, 0, len.max(1) + 1)?;
            if v.len() != len {
                return Err(ctx.bad(
                    &a,
                    format!("{what} of key {index} has {} numbers, expected {len}", v.len()),
                ));
            }
            Ok(v)
        };
        match a.name {
            "name" => k.name = a.value.to_string(),
            "time" => k.time_s = ctx.float(&a)?,
            "qpos" => k.qpos = exact(ctx, model.nq, "qpos")?,
            "qvel" => k.qvel = exact(ctx, model.nv, "qvel")?,
            "ctrl" => k.ctrl = exact(ctx, model.nu(), "ctrl")?,
            "act" | "mpos" | "mquat" => {
                exact(ctx, 0, a.name)?;
            }
            other => ctx.warn(a.pos, format!("<key> attribute '{other}' is unknown, ignored")),
        }
    }
    Ok(k)
}
