//! Numbers for people: every number the lab prints (command-line text, summaries, the app's readouts) that may
//! come from input goes through [`Num`], so a mass of 1e308 reads `1e308` rather than 309 digits.

/// Below this magnitude (and above [`SMALL`]) a number is written plainly; at or above it in scientific notation.
pub const LARGE: f64 = 1e7;
/// Below this magnitude (and not zero) a number without a fixed precision is written in scientific notation.
pub const SMALL: f64 = 1e-4;

/// A number as people read it. `{}`: the shortest form that reads back exactly — plain for `SMALL ≤ |x| < LARGE`
/// (`0.001`, `250`), scientific beyond (`1e300`, `2.5e-9`). `{:.N}`: `N` decimals below [`LARGE`] as `{:.N}` writes
/// them, `N` decimals of the mantissa at or above it (`1.000e300`). Width, fill and sign flags apply to the whole.
/// NaN and the infinities as `NaN`, `inf`, `-inf`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

/// [`Num`] of `x`.
pub fn num(x: f64) -> Num {
    Num(x)
}

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        let a = x.abs();
        let text = match f.precision() {
            _ if !x.is_finite() => format!("{x}"),
            Some(p) if a >= LARGE => format!("{x:.p$e}"),
            Some(p) => format!("{x:.p$}"),
            None if a != 0.0 && !(SMALL..LARGE).contains(&a) => format!("{x:e}"),
            None => format!("{x}"),
        };
        match text.strip_prefix('-') {
            Some(digits) => f.pad_integral(false, "", digits),
            None => f.pad_integral(true, "", &text),
        }
    }
}

/// [`Num`] as a `String`: `{}` (the shortest exact form, scientific outside the usual range).
pub fn fmt_num(x: f64) -> String {
    Num(x).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shortest_exact_and_scientific_beyond_the_usual_range() {
        for (x, want) in [
            (1e308, "1e308"),
            (-1e300, "-1e300"),
            (250.0, "250"),
            (0.001, "0.001"),
            (2.5e-9, "2.5e-9"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
            (1234567.0, "1234567"),
            (12345678.0, "1.2345678e7"),
        ] {
            assert_eq!(Num(x).to_string(), want, "{x:e}");
            // what is written reads back exactly
            if x.is_finite() {
                assert_eq!(want.parse::<f64>().unwrap(), x);
            }
        }
    }

    #[test]
    fn a_precision_keeps_its_decimals_and_widths_and_signs_apply() {
        assert_eq!(format!("{:.3}", Num(1.23456)), "1.235");
        assert_eq!(format!("{:.3}", Num(1e308)), "1.000e308");
        assert_eq!(format!("{:.3}", Num(-4.5e200)), "-4.500e200");
        assert_eq!(format!("{:>8.2}", Num(12.34567)), "   12.35");
        assert_eq!(format!("{:+.1}", Num(2.0)), "+2.0");
        assert_eq!(format!("{:+.1}", Num(-2.0)), "-2.0");
        assert_eq!(format!("{:>12.3}", Num(1e300)).len(), 12);
        // the 300-digit form is never written
        assert!(format!("{:.6}", Num(f64::MAX)).len() < 20);
    }
}
