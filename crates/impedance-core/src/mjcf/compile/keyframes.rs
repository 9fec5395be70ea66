//! `<keyframe><key>`: named states of the model (MuJoCo XML reference, "keyframe/key"): `time`, `qpos` (nq
//! numbers, default qpos0), `qvel` (nv, default 0), `ctrl` (nu, default 0); `act`, `mpos`, `mquat` have nothing
//! to set in this engine (no activations, no mocap bodies) and must be empty.
//!
//! Lengths ([`fill_key_vector`]) as MuJoCo 4.0.1 compiles a key: a vector with fewer numbers than the model's
//! size gives its first entries, and the rest keep their defaults — `qpos` the model's qpos0 (a free joint's
//! body position and unit quaternion `1 0 0 0` from its body pose, a ball joint's `1 0 0 0`, a hinge or slide its
//! `ref`), `qvel`, `act` and `ctrl` zeros (and, in MuJoCo, `mpos`/`mquat` the mocap bodies' poses). This lets a
//! robot's keyframe apply to a scene that appends bodies after it. A vector with more numbers than the model's
//! size is refused naming the key and the attribute.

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
    // the name first, for messages about the key's vectors wherever it is written
    k.name = n.attribute("name").unwrap_or("").to_string();
    for attr in n.attributes() {
        let a = AttrVal::of(n, attr);
        match a.name {
            "name" => {}
            "time" => k.time_s = ctx.float(&a)?,
            "qpos" => fill_key_vector(ctx, &a, index, &k.name, &mut k.qpos)?,
            "qvel" => fill_key_vector(ctx, &a, index, &k.name, &mut k.qvel)?,
            "ctrl" => fill_key_vector(ctx, &a, index, &k.name, &mut k.ctrl)?,
            "act" | "mpos" | "mquat" => fill_key_vector(ctx, &a, index, &k.name, &mut [])?,
            other => ctx.warn(a.pos, format!("<key> attribute '{other}' is unknown, ignored")),
        }
    }
    Ok(k)
}

/// One vector of a key (MuJoCo 4.0.1's rule, see the module doc): the attribute's numbers overwrite the first
/// entries of `out`, which holds the model's defaults (qpos0, or zeros) and keeps them past the numbers given;
/// more numbers than `out.len()` are refused, naming the key (its index, and its name when it has one — a `name`
/// written before the attribute) and the vector.
fn fill_key_vector<'a>(
    ctx: &Ctx<'a>,
    a: &AttrVal<'a>,
    index: usize,
    name: &str,
    out: &mut [f64],
) -> Result<(), MjcfError> {
    let len = out.len();
    // every number is read (and checked finite): the file's size bounds them
    let v = ctx.floats(a, 0, usize::MAX)?;
    if v.len() > len {
        let key = if name.is_empty() {
            format!("key {index}")
        } else {
            format!("key {index} ('{name}')")
        };
        return Err(ctx.bad(
            a,
            format!("{} of {key} has {} numbers, expected at most {len}", a.name, v.len()),
        ));
    }
    out[..v.len()].copy_from_slice(&v);
    Ok(())
}
