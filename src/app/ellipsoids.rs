//! The end-effector ellipsoids in the 3-D view (issue 13 §1): one switch per kind over the view, and a legend
//! with each shown ellipsoid's semi-axis values in its unit (its principal directions on hover), or why it is not
//! drawn. The ellipsoids themselves are [`crate::analysis::ellipsoids`]'s, drawn by the renderer's overlays
//! ([`crate::render::OverlayState::ellipsoids`]) exactly as `impedance-lab render --ellipsoids` draws them.
//!
//! Every arm's ellipsoids are drawn and listed (ALOHA's two arms each get theirs). Quantities of different units
//! share no scale: each ellipsoid's largest semi-axis spans the same number of pixels at any zoom
//! ([`crate::render::overlay::ELLIPSOID_LARGEST_PX`]), so the legend carries the values.

use crate::analysis::{Ellipsoid, EllipsoidKind, PerEllipsoid, Refusal};
use crate::render::overlay::ellipsoid_color;
use crate::simulation::Simulation;

/// The switch's label (short: the symbol the formula panel and the legend use).
pub fn switch_label(kind: EllipsoidKind) -> &'static str {
    match kind {
        EllipsoidKind::CommandedStiffness => "K_p",
        EllipsoidKind::Stiffness => "K_x",
        EllipsoidKind::CommandedDamping => "B_p",
        EllipsoidKind::Damping => "B_x",
        EllipsoidKind::Manipulability => "J J^T",
        EllipsoidKind::Inertia => "Λ",
    }
}

/// What a switch shows on hover: the definition and unit, in the app's fonts' glyphs.
pub fn switch_hover(kind: EllipsoidKind) -> String {
    let what = match kind {
        EllipsoidKind::CommandedStiffness => "commanded stiffness: the position term's K_p",
        EllipsoidKind::Stiffness => {
            "stiffness of the whole controller at this posture: K_x = (J K_eff^-1 J^T)^-1, \
             K_eff = K_q + J^T K_p J (+ the orientation and OSC terms)"
        }
        EllipsoidKind::CommandedDamping => "commanded damping: the position term's B_p",
        EllipsoidKind::Damping => "damping of the whole controller: B_x = (J B_eff^-1 J^T)^-1",
        EllipsoidKind::Manipulability => {
            "manipulability (Yoshikawa 1985): the hand velocities unit joint speeds reach, J J^T"
        }
        EllipsoidKind::Inertia => "inertia (Khatib 1987): the mass the hand feels, Λ = (J M^-1 J^T)^-1",
    };
    format!("{what}; semi-axes in {}", kind.quantity().unit())
}

/// `s` with the superscripts the app's fonts lack written out (`ᵀ` → `^T`, `⁻¹` → `^-1`, `⁺` → `^+`), for the
/// analysis's messages (its matrix names are written for a terminal).
pub fn plain_glyphs(s: &str) -> String {
    s.replace('ᵀ', "^T").replace("⁻¹", "^-1").replace('⁺', "^+")
}

/// The shown kinds, in [`EllipsoidKind::ALL`]'s order.
pub fn shown_kinds(switches: &PerEllipsoid<bool>) -> Vec<EllipsoidKind> {
    EllipsoidKind::ALL.into_iter().filter(|&k| switches[k]).collect()
}

fn color32(kind: EllipsoidKind) -> egui::Color32 {
    let [r, g, b, _] = ellipsoid_color(kind);
    egui::Color32::from_rgb((r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8)
}

/// The row of switches, "ellipsoids: K_p K_x B_p B_x J J^T Λ", each in its ellipsoid's colour; true when one
/// changed.
pub fn switches_ui(ui: &mut egui::Ui, switches: &mut PerEllipsoid<bool>) -> bool {
    let mut changed = false;
    ui.label("ellipsoids");
    for kind in EllipsoidKind::ALL {
        let text = egui::RichText::new(switch_label(kind)).color(color32(kind));
        changed |= ui
            .checkbox(&mut switches[kind], text)
            .on_hover_text(switch_hover(kind))
            .changed();
    }
    changed
}

/// One legend line: the arm, the symbol and the semi-axis values with their unit (largest first), or why it is
/// not drawn; the hover text gives the principal directions.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendLine {
    pub kind: EllipsoidKind,
    pub text: String,
    pub hover: String,
    pub drawn: bool,
}

/// The legend of `readout` (each arm's ellipsoids as the overlays computed them this frame) for `kinds`.
pub fn legend_lines(
    sim: &Simulation,
    readout: &[PerEllipsoid<Result<Ellipsoid, Refusal>>],
    kinds: &[EllipsoidKind],
) -> Vec<LegendLine> {
    let mut lines = Vec::new();
    for (arm, per) in sim.arms.iter().zip(readout) {
        for &kind in kinds {
            let symbol = switch_label(kind);
            lines.push(match &per[kind] {
                Ok(e) => {
                    let values: Vec<String> = e.semi_axes.iter().map(|&v| significant(v)).collect();
                    let hover = (0..3)
                        .map(|i| {
                            let a = e.axes_world[i];
                            format!(
                                "{} {} along ({:+.3}, {:+.3}, {:+.3})",
                                significant(e.semi_axes[i]),
                                e.unit(),
                                a.x,
                                a.y,
                                a.z
                            )
                        })
                        .collect::<Vec<_>>()
                        .join("\n");
                    LegendLine {
                        kind,
                        text: format!("{} {symbol}: {} {}", arm.name(), values.join(" · "), e.unit()),
                        hover: format!("principal axes (world frame):\n{hover}"),
                        drawn: true,
                    }
                }
                Err(why) => LegendLine {
                    kind,
                    text: format!("{} {symbol}: not drawn", arm.name()),
                    hover: plain_glyphs(&why.to_string()),
                    drawn: false,
                },
            });
        }
    }
    lines
}

/// Four significant digits, plain below 10⁵ and above 10⁻³, else in scientific notation (Λ near a singularity).
pub fn significant(v: f64) -> String {
    let a = v.abs();
    if !v.is_finite() {
        format!("{v}")
    } else if a == 0.0 || (1e-3..1e5).contains(&a) {
        let decimals = if a == 0.0 {
            0
        } else {
            (3 - a.log10().floor() as i32).max(0) as usize
        };
        format!("{v:.decimals$}")
    } else {
        format!("{v:.3e}")
    }
}

/// The legend, in a translucent frame: a line per arm and shown kind, its colour, the refusal in words where
/// one is not drawn (hover: the axes, or the whole reason).
pub fn legend_ui(ui: &mut egui::Ui, lines: &[LegendLine]) {
    egui::Frame::new()
        .fill(egui::Color32::from_rgba_unmultiplied(20, 20, 28, 200))
        .inner_margin(6.0)
        .corner_radius(4.0)
        .show(ui, |ui| {
            ui.style_mut().wrap_mode = Some(egui::TextWrapMode::Extend);
            for line in lines {
                let mut text = egui::RichText::new(&line.text).color(color32(line.kind));
                if !line.drawn {
                    text = text.italics();
                }
                ui.label(text).on_hover_text(&line.hover);
                if !line.drawn {
                    // the reason, shortened, under the line (the whole one on hover)
                    ui.label(egui::RichText::new(short_reason(&line.hover)).small().weak())
                        .on_hover_text(&line.hover);
                }
            }
        });
}

/// The first clause of a refusal (up to its first parenthesis), for the legend line under a kind not drawn.
fn short_reason(reason: &str) -> String {
    let cut = reason.find(" (").unwrap_or(reason.len());
    reason[..cut].to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn significant_digits() {
        assert_eq!(significant(812.345), "812.3");
        assert_eq!(significant(60.0), "60.00");
        assert_eq!(significant(0.012345), "0.01235");
        assert_eq!(significant(2.5e7), "2.500e7");
        assert_eq!(significant(0.0), "0");
    }

    #[test]
    fn plain_glyphs_replace_the_superscripts() {
        assert_eq!(plain_glyphs("J M⁻¹ Jᵀ"), "J M^-1 J^T");
        assert_eq!(
            short_reason("K_eff: not positive definite (eigenvalues …)"),
            "K_eff: not positive definite"
        );
    }
}
