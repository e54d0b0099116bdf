//! Checks of single values, each error pointing at the value, and the number format of messages.

use std::f64::consts::PI;

use glam::DVec2;
use toml::Spanned;

use crate::error::Source;
use crate::raw::Xy;
use crate::ScenarioError;

/// The unit a value is given in, for messages.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Unit {
    /// Metres.
    M,
    /// Metres per second.
    MPerS,
    /// Metres per second squared.
    MPerS2,
    /// Seconds.
    S,
    /// Radians per second.
    RadPerS,
    /// Radians per second squared.
    RadPerS2,
}

impl Unit {
    fn as_str(self) -> &'static str {
        match self {
            Self::M => "m",
            Self::MPerS => "m/s",
            Self::MPerS2 => "m/s²",
            Self::S => "s",
            Self::RadPerS => "rad/s",
            Self::RadPerS2 => "rad/s²",
        }
    }
}

/// A number for a message: at most 6 decimals, without trailing zeros (`0.1`, not
/// `0.09999999999999998`), never `0` for a small non-zero value, and in exponent notation from
/// 1e15 on (not 309 digits for `1e308`).
pub(crate) fn num(x: f64) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    if x.abs() >= 1e15 {
        return format!("{x:e}");
    }
    let fixed = format!("{x:.6}");
    let trimmed = fixed.trim_end_matches('0').trim_end_matches('.');
    match trimmed {
        "0" | "-0" if x != 0.0 => format!("{x:e}"),
        "-0" => "0".to_owned(),
        _ => trimmed.to_owned(),
    }
}

/// A point for a message: `(x, y)`.
pub(crate) fn pt(p: DVec2) -> String {
    format!("({}, {})", num(p.x), num(p.y))
}

/// A finite number.
pub(crate) fn finite(src: &Source<'_>, key: &str, v: &Spanned<f64>) -> Result<f64, ScenarioError> {
    let x = *v.get_ref();
    if x.is_finite() {
        Ok(x)
    } else {
        Err(src.at(
            v.span(),
            format!("`{key}` must be a finite number, got {x}"),
        ))
    }
}

pub use vrvo_dynamics::MAX_WATCHDOG_S;

/// A watchdog: a number of seconds in `(0, MAX_WATCHDOG_S]`.
pub(crate) fn watchdog(
    src: &Source<'_>,
    key: &str,
    v: &Spanned<f64>,
) -> Result<f64, ScenarioError> {
    let x = positive(src, key, v, Unit::S)?;
    if x <= MAX_WATCHDOG_S {
        Ok(x)
    } else {
        Err(src.at(
            v.span(),
            format!(
                "`{key}` must be at most {} s (an hour), got {} s",
                num(MAX_WATCHDOG_S),
                num(x)
            ),
        ))
    }
}

/// A finite, positive number given in `unit`.
pub(crate) fn positive(
    src: &Source<'_>,
    key: &str,
    v: &Spanned<f64>,
    unit: Unit,
) -> Result<f64, ScenarioError> {
    let x = finite(src, key, v)?;
    if x > 0.0 {
        Ok(x)
    } else {
        Err(src.at(
            v.span(),
            format!("`{key}` must be positive, got {} {}", num(x), unit.as_str()),
        ))
    }
}

/// A finite, non-negative number given in `unit`.
pub(crate) fn non_negative(
    src: &Source<'_>,
    key: &str,
    v: &Spanned<f64>,
    unit: Unit,
) -> Result<f64, ScenarioError> {
    let x = finite(src, key, v)?;
    if x >= 0.0 {
        Ok(x)
    } else {
        Err(src.at(
            v.span(),
            format!(
                "`{key}` must not be negative, got {} {}",
                num(x),
                unit.as_str()
            ),
        ))
    }
}

/// An angular penalty in `[0, π]` (rad).
pub(crate) fn angle_penalty(
    src: &Source<'_>,
    key: &str,
    v: &Spanned<f64>,
) -> Result<f64, ScenarioError> {
    let x = finite(src, key, v)?;
    if (0.0..=PI).contains(&x) {
        Ok(x)
    } else {
        Err(src.at(
            v.span(),
            format!("`{key}` must be between 0 and π rad, got {}", num(x)),
        ))
    }
}

/// A share in `(0, 1]`.
pub(crate) fn share(src: &Source<'_>, key: &str, v: &Spanned<f64>) -> Result<f64, ScenarioError> {
    let x = finite(src, key, v)?;
    if x > 0.0 && x <= 1.0 {
        Ok(x)
    } else {
        Err(src.at(
            v.span(),
            format!("`{key}` must be in (0, 1], got {}", num(x)),
        ))
    }
}

/// An integer of at least `min`, as a count.
pub(crate) fn count(
    src: &Source<'_>,
    key: &str,
    v: &Spanned<i64>,
    min: i64,
) -> Result<usize, ScenarioError> {
    let n = *v.get_ref();
    if n < min {
        return Err(src.at(v.span(), format!("`{key}` must be at least {min}, got {n}")));
    }
    usize::try_from(n).map_err(|_| src.at(v.span(), format!("`{key}` is too large: {n}")))
}

/// A point or vector with finite coordinates (m or m/s).
pub(crate) fn point(src: &Source<'_>, key: &str, v: &Spanned<Xy>) -> Result<DVec2, ScenarioError> {
    let p = v.get_ref().vec();
    if p.is_finite() {
        Ok(p)
    } else {
        Err(src.at(
            v.span(),
            format!(
                "`{key}` must have finite coordinates, got [{}, {}]",
                p.x, p.y
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn num_rounds_float_noise_and_keeps_small_values_visible() {
        assert_eq!(num(0.5 - 0.4), "0.1");
        assert_eq!(num(2.0), "2");
        assert_eq!(num(-0.25), "-0.25");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(-0.0), "0");
        assert_eq!(num(1e-9), "1e-9");
        assert_eq!(num(-1e-12), "-1e-12");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(num(f64::NEG_INFINITY), "-inf");
    }
}
