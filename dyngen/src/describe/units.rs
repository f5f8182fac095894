//! Quantities written as strings with a unit, such as `"120 mm"` or `"90 deg"`.
//!
//! A plain number is taken in SI units. A string is `NUMBER UNIT` (the space is optional).
//! Conversions are exact where the factor is a power of ten: the number is divided by 10, 100
//! or 1000, which rounds once (so `"120 mm"` is exactly the f64 nearest to 0.12). Degrees are
//! converted as `x / 180 * pi`, exact for multiples of 180 degrees and for 90 and 45 degrees.

/// The physical dimension a field expects; decides which units are accepted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    Length,
    Angle,
    Mass,
    Inertia,
    AngularVelocity,
    LinearVelocity,
    Acceleration,
    Force,
    Torque,
    /// Gear ratios and other pure numbers: no unit is accepted.
    Ratio,
    /// Viscous friction: N m s/rad or N s/m.
    Damping,
}

enum Factor {
    One,
    Divide(f64),
    Degrees,
}

impl Dimension {
    fn units(self) -> &'static [(&'static str, Factor)] {
        use Factor::*;
        match self {
            Dimension::Length => &[("m", One), ("cm", Divide(100.0)), ("mm", Divide(1000.0))],
            Dimension::Angle => &[("rad", One), ("deg", Degrees)],
            Dimension::Mass => &[("kg", One), ("g", Divide(1000.0))],
            Dimension::Inertia => &[("kg m^2", One), ("kg*m^2", One), ("kg.m^2", One)],
            Dimension::AngularVelocity => &[("rad/s", One), ("deg/s", Degrees)],
            Dimension::LinearVelocity => &[("m/s", One), ("mm/s", Divide(1000.0))],
            Dimension::Acceleration => &[("m/s^2", One)],
            Dimension::Force => &[("N", One)],
            Dimension::Torque => &[("N m", One), ("N*m", One), ("Nm", One)],
            Dimension::Ratio => &[],
            Dimension::Damping => &[("N m s/rad", One), ("N s/m", One)],
        }
    }

    pub fn describe(self) -> &'static str {
        match self {
            Dimension::Length => "a length (m, or a string in m, cm or mm)",
            Dimension::Angle => "an angle (rad, or a string in rad or deg)",
            Dimension::Mass => "a mass (kg, or a string in kg or g)",
            Dimension::Inertia => "a moment of inertia (kg m^2)",
            Dimension::AngularVelocity => "an angular velocity (rad/s, or a string in deg/s)",
            Dimension::LinearVelocity => "a velocity (m/s, or a string in mm/s)",
            Dimension::Acceleration => "an acceleration (m/s^2)",
            Dimension::Force => "a force (N)",
            Dimension::Torque => "a torque (N m)",
            Dimension::Ratio => "a plain number",
            Dimension::Damping => "a viscous friction coefficient (N m s/rad or N s/m)",
        }
    }

    fn accepted(self) -> String {
        let names: Vec<&str> = self.units().iter().map(|(u, _)| *u).collect();
        names.join(", ")
    }
}

/// Parses `"NUMBER UNIT"` for the given dimension, returning the value in SI units.
pub fn parse_quantity(text: &str, dimension: Dimension) -> Result<f64, String> {
    let text = text.trim();
    let split = text
        .char_indices()
        .find(|&(i, c)| {
            c.is_ascii_alphabetic() && !is_exponent(text, i) && !text[..i].is_empty() || c == ' '
        })
        .map(|(i, _)| i)
        .unwrap_or(text.len());
    let (number, unit) = text.split_at(split);
    let unit = unit.trim();
    let value: f64 = number.trim().parse().map_err(|_| {
        format!(
            "cannot read \"{text}\" as {}: \"{}\" is not a number",
            dimension.describe(),
            number.trim()
        )
    })?;
    if unit.is_empty() {
        return Ok(value);
    }
    let unit_normalised = unit.split_whitespace().collect::<Vec<_>>().join(" ");
    for (name, factor) in dimension.units() {
        if *name == unit_normalised {
            return Ok(match factor {
                Factor::One => value,
                Factor::Divide(d) => value / d,
                Factor::Degrees => value / 180.0 * std::f64::consts::PI,
            });
        }
    }
    let accepted = dimension.accepted();
    Err(if accepted.is_empty() {
        format!(
            "\"{text}\" has a unit, but this field is {}",
            dimension.describe()
        )
    } else {
        format!(
            "unknown unit \"{unit}\" in \"{text}\": this field is {}; units accepted: {accepted}",
            dimension.describe()
        )
    })
}

/// `e` or `E` inside a number such as `1.5e-3` is an exponent, not the start of a unit.
fn is_exponent(text: &str, i: usize) -> bool {
    let bytes = text.as_bytes();
    if !matches!(bytes[i], b'e' | b'E') || i == 0 || !bytes[i - 1].is_ascii_digit() {
        return false;
    }
    match bytes.get(i + 1) {
        Some(b'+' | b'-') => bytes.get(i + 2).is_some_and(|b| b.is_ascii_digit()),
        Some(b) => b.is_ascii_digit(),
        None => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn powers_of_ten_divide_once() {
        assert_eq!(parse_quantity("120 mm", Dimension::Length), Ok(0.12));
        assert_eq!(parse_quantity("120mm", Dimension::Length), Ok(0.12));
        assert_eq!(parse_quantity("2.5 cm", Dimension::Length), Ok(0.025));
        assert_eq!(parse_quantity("430 g", Dimension::Mass), Ok(0.43));
        assert_eq!(parse_quantity("1.5e3 mm", Dimension::Length), Ok(1.5));
    }

    #[test]
    fn degrees_are_exact_at_right_angles() {
        assert_eq!(parse_quantity("90 deg", Dimension::Angle), Ok(PI / 2.0));
        assert_eq!(parse_quantity("-180 deg", Dimension::Angle), Ok(-PI));
        assert_eq!(parse_quantity("45 deg", Dimension::Angle), Ok(PI / 4.0));
        assert_eq!(parse_quantity("0.5 rad", Dimension::Angle), Ok(0.5));
    }

    #[test]
    fn wrong_dimension_is_refused_with_the_accepted_units() {
        let err = parse_quantity("90 deg", Dimension::Length).unwrap_err();
        assert!(err.contains("unknown unit \"deg\""), "{err}");
        assert!(err.contains("m, cm, mm"), "{err}");
        let err = parse_quantity("3 kg", Dimension::Ratio).unwrap_err();
        assert!(err.contains("plain number"), "{err}");
        let err = parse_quantity("abc mm", Dimension::Length).unwrap_err();
        assert!(err.contains("not a number"), "{err}");
    }

    #[test]
    fn bare_string_numbers_are_si() {
        assert_eq!(parse_quantity(" 1e-3 ", Dimension::Inertia), Ok(1e-3));
        assert_eq!(
            parse_quantity("4.5e-4 kg m^2", Dimension::Inertia),
            Ok(4.5e-4)
        );
    }
}
