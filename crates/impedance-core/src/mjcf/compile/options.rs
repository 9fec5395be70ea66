//! `<compiler>` and `<option>`: the compiler settings the loader uses and the simulation options.

use super::{Compiler, InertiaFromGeom};
use crate::mjcf::error::MjcfError;
use crate::mjcf::parse::{AttrVal, Ctx, Node, at};
use crate::model::{Cone, Integrator, Options};
use nalgebra::Vector3;

pub(super) fn read_compiler<'a>(ctx: &mut Ctx<'a>, n: Node<'a>, c: &mut Compiler<'a>) -> Result<(), MjcfError> {
    for attr in n.attributes() {
        let a = AttrVal::of(n, attr);
        match a.name {
            "angle" => c.angle_deg = ctx.keyword(&a, &["radian", "degree"])? == 1,
            "meshdir" => c.meshdir = Some(a.value),
            "assetdir" => c.assetdir = Some(a.value),
            "eulerseq" => {
                let s = a.value.as_bytes();
                match <[u8; 3]>::try_from(s) {
                    Ok(seq) if seq.iter().all(|ch| b"xyzXYZ".contains(ch)) => c.eulerseq = seq,
                    _ => return Err(ctx.bad(&a, "expected 3 characters from x, y, z, X, Y, Z")),
                }
            }
            "autolimits" => c.autolimits = ctx.boolean(&a)?,
            "inertiafromgeom" => {
                c.inertiafromgeom = match ctx.keyword(&a, &["false", "true", "auto"])? {
                    0 => InertiaFromGeom::False,
                    1 => InertiaFromGeom::True,
                    _ => InertiaFromGeom::Auto,
                }
            }
            "inertiagrouprange" => {
                let v = ctx.floats(&a, 2, 2)?;
                if v.iter().any(|x| x.fract() != 0.0) {
                    return Err(ctx.bad(&a, "expected two integers"));
                }
                c.inertiagrouprange = (v[0] as i32, v[1] as i32);
            }
            "boundmass" | "boundinertia" => {
                let v = ctx.float(&a)?;
                if v < 0.0 {
                    return Err(ctx.bad(&a, "must be non-negative"));
                }
                if a.name == "boundmass" {
                    c.boundmass = v
                } else {
                    c.boundinertia = v
                }
            }
            "balanceinertia" => c.balanceinertia = ctx.boolean(&a)?,
            "settotalmass" => c.settotalmass = ctx.float(&a)?,
            "discardvisual" => c.discardvisual = ctx.boolean(&a)?,
            "strippath" => c.strippath = ctx.boolean(&a)?,
            "fitaabb" => c.fitaabb = ctx.boolean(&a)?,
            "coordinate" => {
                if a.value.trim() != "local" {
                    return Err(ctx.unsupported(a.pos, "compiler", Some("coordinate"), "only local coordinates"));
                }
            }
            "fusestatic" => {
                if ctx.boolean(&a)? {
                    ctx.warn(
                        a.pos,
                        "compiler fusestatic=\"true\" is not implemented: static bodies are kept",
                    );
                }
            }
            // Rendering, compiler threads, saving inertials to XML, free-joint alignment (free joints are
            // refused): no effect on this engine's model.
            "texturedir" | "usethread" | "saveinertial" | "alignfree" => {}
            // Not in MuJoCo 4.0.1's schema (it refuses them: "unrecognized attribute"); `exactmeshinertia` is
            // now `mesh/@inertia`.
            "exactmeshinertia" | "convexhull" | "maxhullvert" => {
                return Err(ctx.bad(
                    &a,
                    "is not a <compiler> attribute in MuJoCo 4.0.1 (mesh inertia is set by <mesh inertia=...>)",
                ));
            }
            other => ctx.warn(
                a.pos,
                format!("<compiler> attribute '{other}' is not supported, ignored"),
            ),
        }
    }
    for ch in ctx.elements(n) {
        ctx.warn(
            at(ch),
            format!(
                "element <{}> in <compiler> is not supported, ignored",
                ch.tag_name().name()
            ),
        );
    }
    Ok(())
}

/// Numbers of `a` (1 to `N`) written over the first components of `v`, as MuJoCo 4.0.1 reads `o_solref`,
/// `o_solimp` and `o_friction` (`xml_native_reader.cc`, `ReadAttr` with `exact=false`); non-finite numbers refused.
fn fill<'a, const N: usize>(ctx: &Ctx<'a>, a: &AttrVal<'a>, v: &mut [f64; N]) -> Result<(), MjcfError> {
    for (o, x) in v.iter_mut().zip(ctx.floats(a, 1, N)?) {
        *o = x;
    }
    Ok(())
}

/// A non-negative integer option (`ccd_iterations`).
fn count<'a>(ctx: &Ctx<'a>, a: &AttrVal<'a>) -> Result<usize, MjcfError> {
    let v = ctx.int(a)?;
    usize::try_from(v).map_err(|_| ctx.bad(a, format!("{} must be a non-negative integer, got {v}", a.name)))
}

/// `<option>` and its `<flag>`s, MuJoCo 4.0.1's names and defaults (XML reference "option", `mj_defaultOption`).
/// The contact settings (`cone`, `impratio`, `o_margin`, `o_solref`, `o_solimp`, `o_friction`, `ccd_iterations`,
/// `ccd_tolerance`, flags `override`, `filterparent`, `multiccd`) go to [`Options::contact`]. MuJoCo accepts some
/// that have no meaning and this loader refuses them: impratio ≤ 0 (MuJoCo clamps it to 1e-15, which takes the
/// friction out of elliptic cones), a negative o_margin or o_friction, ccd_iterations or ccd_tolerance.
/// `nativeccd="disable"` (MuJoCo's libccd collider) and `noslip_iterations` > 0 (the no-slip solver) warn: this
/// engine has neither. Returns the position of the contact flag when one is given.
pub(super) fn read_option<'a>(ctx: &mut Ctx<'a>, n: Node<'a>, opt: &mut Options) -> Result<Option<usize>, MjcfError> {
    for attr in n.attributes() {
        let a = AttrVal::of(n, attr);
        match a.name {
            "timestep" => {
                let v = ctx.float(&a)?;
                if v <= 0.0 {
                    return Err(ctx.bad(&a, "timestep must be positive"));
                }
                opt.timestep_s = v;
            }
            "gravity" => opt.gravity_m_per_s2 = Vector3::from(ctx.vec3(&a)?),
            "viscosity" => {
                let v = ctx.float(&a)?;
                if v < 0.0 {
                    return Err(ctx.bad(&a, "viscosity must be non-negative"));
                }
                opt.viscosity = v;
            }
            "density" => {
                let v = ctx.float(&a)?;
                if v < 0.0 {
                    return Err(ctx.bad(&a, "density must be non-negative"));
                }
                opt.density_kg_per_m3 = v;
            }
            "wind" => opt.wind_m_per_s = Vector3::from(ctx.vec3(&a)?),
            "magnetic" => opt.magnetic = Vector3::from(ctx.vec3(&a)?),
            "integrator" => match ctx.keyword(&a, &["Euler", "RK4", "implicit", "implicitfast"])? {
                0 => opt.integrator = Integrator::Euler,
                1 => opt.integrator = Integrator::Rk4,
                2 => {
                    opt.integrator = Integrator::ImplicitFast;
                    ctx.warn(
                        a.pos,
                        "integrator 'implicit' is not supported, using implicitfast (no Coriolis derivatives)",
                    );
                }
                _ => opt.integrator = Integrator::ImplicitFast,
            },
            "cone" => {
                opt.contact.cone = match ctx.keyword(&a, &["pyramidal", "elliptic"])? {
                    0 => Cone::Pyramidal,
                    _ => Cone::Elliptic,
                }
            }
            "impratio" => {
                let v = ctx.float(&a)?;
                if v <= 0.0 {
                    return Err(ctx.bad(
                        &a,
                        format!(
                            "impratio must be positive, got {v} (MuJoCo clamps it to 1e-15, which takes the friction \
                             out of elliptic cones)"
                        ),
                    ));
                }
                opt.contact.impratio = v;
            }
            "o_margin" => {
                let v = ctx.float(&a)?;
                if v < 0.0 {
                    return Err(ctx.bad(&a, format!("o_margin must be non-negative, got {v}")));
                }
                opt.contact.o_margin_m = v;
            }
            "o_solref" => fill(ctx, &a, &mut opt.contact.o_solref)?,
            "o_solimp" => fill(ctx, &a, &mut opt.contact.o_solimp)?,
            "o_friction" => {
                let mut f = opt.contact.o_friction;
                fill(ctx, &a, &mut f)?;
                if let Some((k, x)) = f.iter().enumerate().find(|(_, x)| **x < 0.0) {
                    return Err(ctx.bad(&a, format!("o_friction must be non-negative, number {} is {x}", k + 1)));
                }
                opt.contact.o_friction = f;
            }
            "ccd_iterations" => opt.contact.ccd_iterations = count(ctx, &a)?,
            "ccd_tolerance" => {
                let v = ctx.float(&a)?;
                if v < 0.0 {
                    return Err(ctx.bad(&a, format!("ccd_tolerance must be non-negative, got {v}")));
                }
                opt.contact.ccd_tolerance = v;
            }
            "noslip_iterations" => {
                let v = ctx.int(&a)?;
                if v > 0 {
                    ctx.warn(
                        a.pos,
                        format!(
                            "noslip_iterations=\"{v}\": the no-slip solver is not implemented by this engine, ignored"
                        ),
                    );
                }
            }
            other => ctx.warn(
                a.pos,
                format!("<option> attribute '{other}' is not supported by this engine, ignored"),
            ),
        }
    }
    let mut contact_pos = None;
    let mut gravity_off = false;
    for ch in ctx.elements(n) {
        if ch.tag_name().name() != "flag" {
            ctx.warn(
                at(ch),
                format!(
                    "element <{}> in <option> is not supported, ignored",
                    ch.tag_name().name()
                ),
            );
            continue;
        }
        for attr in ch.attributes() {
            let a = AttrVal::of(ch, attr);
            let enable = ctx.keyword(&a, &["disable", "enable"])? == 1;
            match a.name {
                "contact" => {
                    opt.contact_enabled = enable;
                    contact_pos = Some(a.pos);
                }
                "limit" => opt.limit_enabled = enable,
                "frictionloss" => opt.frictionloss_enabled = enable,
                "sensor" => opt.sensor_enabled = enable,
                "gravity" => gravity_off = !enable,
                "override" => opt.contact.override_enabled = enable,
                "filterparent" => opt.contact.filterparent_enabled = enable,
                // a disable flag in MuJoCo 4.0.1 (mjDSBL_MULTICCD): on unless disabled
                "multiccd" => opt.contact.multiccd_enabled = enable,
                "nativeccd" => {
                    if !enable {
                        ctx.warn(
                            a.pos,
                            "nativeccd=\"disable\" asks for MuJoCo's libccd convex collider: only MuJoCo's native \
                             convex collider is implemented by this engine, flag ignored",
                        );
                    }
                }
                name => {
                    const DEFAULT_ON: [&str; 15] = [
                        "constraint",
                        "equality",
                        "spring",
                        "damper",
                        "clampctrl",
                        "warmstart",
                        "actuation",
                        "refsafe",
                        "midphase",
                        "eulerdamp",
                        "autoreset",
                        "passive",
                        "island",
                        "contact",
                        "limit",
                    ];
                    // MuJoCo 4.0.1's enable flags (mjtEnableBit) but override, which is read above
                    const DEFAULT_OFF: [&str; 7] = [
                        "energy",
                        "fwdinv",
                        "invdiscrete",
                        "sleep",
                        "diagexact",
                        "ipc",
                        "speculative",
                    ];
                    if DEFAULT_ON.contains(&name) {
                        if !enable {
                            ctx.warn(
                                a.pos,
                                format!("option flag '{name}' is not supported by this engine, ignored"),
                            );
                        }
                    } else if DEFAULT_OFF.contains(&name) {
                        if enable {
                            ctx.warn(
                                a.pos,
                                format!("option flag '{name}' is not supported by this engine, ignored"),
                            );
                        }
                    } else {
                        ctx.warn(a.pos, format!("unknown option flag '{name}', ignored"));
                    }
                }
            }
        }
    }
    if gravity_off {
        opt.gravity_m_per_s2 = Vector3::zeros();
    }
    Ok(contact_pos)
}
