//! Physical units. Every quantity is converted to SI on parsing and carries a [`Dim`]: the
//! exponents of metre, kilogram, second and radian. Angles are their own dimension (not
//! dimensionless) so that `N*m/rad` (a rotational stiffness) is not confused with `N*m`
//! (a torque) and a door range in metres is caught. A unit is a product of atoms with
//! optional integer powers, joined by `*` and `/` without spaces: `N*m*s/rad`, `kg*m^2`.

use std::fmt;

/// Exponents of m, kg, s, rad.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Dim {
    pub m: i8,
    pub kg: i8,
    pub s: i8,
    pub rad: i8,
}

impl Dim {
    pub const NONE: Dim = Dim::new(0, 0, 0, 0);
    pub const LENGTH: Dim = Dim::new(1, 0, 0, 0);
    pub const MASS: Dim = Dim::new(0, 1, 0, 0);
    pub const TIME: Dim = Dim::new(0, 0, 1, 0);
    pub const ANGLE: Dim = Dim::new(0, 0, 0, 1);
    pub const FORCE: Dim = Dim::new(1, 1, -2, 0);
    pub const TORQUE: Dim = Dim::new(2, 1, -2, 0);
    pub const VELOCITY: Dim = Dim::new(1, 0, -1, 0);
    pub const ANGULAR_VELOCITY: Dim = Dim::new(0, 0, -1, 1);
    pub const LINEAR_STIFFNESS: Dim = Dim::new(0, 1, -2, 0);
    pub const ROTATIONAL_STIFFNESS: Dim = Dim::new(2, 1, -2, -1);
    pub const LINEAR_DAMPING: Dim = Dim::new(0, 1, -1, 0);
    pub const ROTATIONAL_DAMPING: Dim = Dim::new(2, 1, -1, -1);
    pub const INERTIA: Dim = Dim::new(2, 1, 0, 0);

    pub const fn new(m: i8, kg: i8, s: i8, rad: i8) -> Dim {
        Dim { m, kg, s, rad }
    }

    pub fn powi(self, k: i8) -> Dim {
        Dim::new(self.m * k, self.kg * k, self.s * k, self.rad * k)
    }

    /// Half of every exponent, if all are even (for `sqrt`).
    pub fn sqrt(self) -> Option<Dim> {
        let h = |e: i8| (e % 2 == 0).then_some(e / 2);
        Some(Dim::new(h(self.m)?, h(self.kg)?, h(self.s)?, h(self.rad)?))
    }

    /// A name for the dimension, if it is a common one.
    pub fn name(self) -> Option<&'static str> {
        NAMED
            .iter()
            .find(|(d, _, _)| *d == self)
            .map(|(_, n, _)| *n)
    }

    /// The unit the dimension is usually written in, e.g. `N*m/rad`.
    pub fn unit(self) -> String {
        if let Some((_, _, u)) = NAMED.iter().find(|(d, _, _)| *d == self) {
            return u.to_string();
        }
        let mut num = Vec::new();
        let mut den = Vec::new();
        for (e, n) in [
            (self.kg, "kg"),
            (self.m, "m"),
            (self.s, "s"),
            (self.rad, "rad"),
        ] {
            let part = |k: i8| {
                if k == 1 {
                    n.to_string()
                } else {
                    format!("{n}^{k}")
                }
            };
            if e > 0 {
                num.push(part(e));
            } else if e < 0 {
                den.push(part(-e));
            }
        }
        let num = if num.is_empty() {
            "1".to_string()
        } else {
            num.join("*")
        };
        if den.is_empty() {
            num
        } else {
            format!("{num}/{}", den.join("/"))
        }
    }
}

/// Common dimensions: (dimension, name, usual unit).
const NAMED: &[(Dim, &str, &str)] = &[
    (Dim::NONE, "a plain number", "no unit"),
    (Dim::LENGTH, "a length", "m"),
    (Dim::MASS, "a mass", "kg"),
    (Dim::TIME, "a duration", "s"),
    (Dim::ANGLE, "an angle", "rad"),
    (Dim::FORCE, "a force", "N"),
    (Dim::TORQUE, "a torque", "N*m"),
    (Dim::VELOCITY, "a velocity", "m/s"),
    (Dim::ANGULAR_VELOCITY, "an angular velocity", "rad/s"),
    (Dim::LINEAR_STIFFNESS, "a linear stiffness", "N/m"),
    (
        Dim::ROTATIONAL_STIFFNESS,
        "a rotational stiffness",
        "N*m/rad",
    ),
    (Dim::LINEAR_DAMPING, "a linear damping", "N*s/m"),
    (Dim::ROTATIONAL_DAMPING, "a rotational damping", "N*m*s/rad"),
    (Dim::INERTIA, "a moment of inertia", "kg*m^2"),
    (Dim::new(0, 0, -1, 0), "a frequency", "Hz"),
    (Dim::new(2, 0, 0, 0), "an area", "m^2"),
];

impl std::ops::Mul for Dim {
    type Output = Dim;
    fn mul(self, o: Dim) -> Dim {
        Dim::new(self.m + o.m, self.kg + o.kg, self.s + o.s, self.rad + o.rad)
    }
}

impl std::ops::Div for Dim {
    type Output = Dim;
    fn div(self, o: Dim) -> Dim {
        Dim::new(self.m - o.m, self.kg - o.kg, self.s - o.s, self.rad - o.rad)
    }
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.name() {
            Some(n) if *self == Dim::NONE => f.write_str(n),
            Some(n) => write!(f, "{n} ({})", self.unit()),
            None => write!(f, "a quantity in {}", self.unit()),
        }
    }
}

/// Unit atoms: name, factor to SI, dimension.
pub const ATOMS: &[(&str, f64, Dim)] = &[
    ("m", 1.0, Dim::LENGTH),
    ("cm", 0.01, Dim::LENGTH),
    ("mm", 0.001, Dim::LENGTH),
    ("km", 1000.0, Dim::LENGTH),
    ("kg", 1.0, Dim::MASS),
    ("g", 0.001, Dim::MASS),
    ("s", 1.0, Dim::TIME),
    ("ms", 0.001, Dim::TIME),
    ("min", 60.0, Dim::TIME),
    ("Hz", 1.0, Dim::new(0, 0, -1, 0)),
    ("rad", 1.0, Dim::ANGLE),
    ("deg", std::f64::consts::PI / 180.0, Dim::ANGLE),
    ("rev", 2.0 * std::f64::consts::PI, Dim::ANGLE),
    ("N", 1.0, Dim::FORCE),
    ("kN", 1000.0, Dim::FORCE),
];

/// Why a unit string was rejected: the offending atom (byte range within the unit text) and
/// a message.
#[derive(Debug, PartialEq)]
pub struct UnitError {
    pub start: usize,
    pub end: usize,
    pub message: String,
    pub suggestion: Option<&'static str>,
}

/// Whether `a` is a whole multiple (≥ 1) of `b`, to a relative 1e-6: the test of a horizon
/// against a time step, and of a grid node's time against the plan's grid.
pub fn is_whole_multiple(a: f64, b: f64) -> bool {
    let n = a / b;
    n.is_finite() && n.round() >= 1.0 && (n - n.round()).abs() <= 1e-6 * n.max(1.0)
}

/// Parse a unit such as `N*m/rad` into (factor to SI, dimension). `/` applies to the atom
/// right after it only (`N*m*s/rad` = N·m·s·rad⁻¹).
pub fn parse_unit(text: &str) -> Result<(f64, Dim), UnitError> {
    let mut factor = 1.0;
    let mut dim = Dim::NONE;
    let mut pos = 0;
    let mut divide = false;
    for part in text.split_inclusive(['*', '/']) {
        let (atom_text, next_div) = match part.strip_suffix('*') {
            Some(a) => (a, false),
            None => match part.strip_suffix('/') {
                Some(a) => (a, true),
                None => (part, false),
            },
        };
        let (name, power) = match atom_text.split_once('^') {
            Some((n, p)) => match p.parse::<i8>() {
                Ok(k) if (-9..=9).contains(&k) && k != 0 => (n, k),
                _ => {
                    return Err(UnitError {
                        start: pos,
                        end: pos + atom_text.len(),
                        message: format!("`{atom_text}` has an invalid power (use -9..=9, not 0)"),
                        suggestion: None,
                    });
                }
            },
            None => (atom_text, 1),
        };
        let Some((_, f, d)) = ATOMS.iter().find(|(n, _, _)| *n == name) else {
            let suggestion = crate::suggest::closest(name, ATOMS.iter().map(|(n, _, _)| *n));
            return Err(UnitError {
                start: pos,
                end: pos + name.len(),
                message: format!("unknown unit `{name}`"),
                suggestion,
            });
        };
        let k = if divide { -power } else { power };
        factor *= f.powi(k as i32);
        dim = dim * d.powi(k);
        pos += part.len();
        divide = next_div;
    }
    Ok((factor, dim))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn composite_units() {
        assert_eq!(parse_unit("N*m/rad").unwrap().1, Dim::ROTATIONAL_STIFFNESS);
        assert_eq!(parse_unit("N*m*s/rad").unwrap().1, Dim::ROTATIONAL_DAMPING);
        assert_eq!(parse_unit("N*s/m").unwrap().1, Dim::LINEAR_DAMPING);
        assert_eq!(parse_unit("kg*m^2").unwrap().1, Dim::INERTIA);
        assert_eq!(parse_unit("rad/s").unwrap().1, Dim::ANGULAR_VELOCITY);
        let (f, d) = parse_unit("deg").unwrap();
        assert!((f - 0.017453292519943295).abs() < 1e-15 && d == Dim::ANGLE);
        let (f, d) = parse_unit("g*cm^2").unwrap();
        assert!((f - 1e-7).abs() < 1e-20 && d == Dim::INERTIA);
        assert_eq!(parse_unit("ms").unwrap(), (0.001, Dim::TIME));
    }

    #[test]
    fn unknown_units_are_located() {
        let e = parse_unit("N*mm/rads").unwrap_err();
        assert_eq!((e.start, e.end), (5, 9));
        assert_eq!(e.suggestion, Some("rad"));
    }

    #[test]
    fn dims_print_readably() {
        assert_eq!(
            Dim::ROTATIONAL_DAMPING.to_string(),
            "a rotational damping (N*m*s/rad)"
        );
        assert_eq!(Dim::new(3, 0, 0, 0).unit(), "m^3");
        assert_eq!(Dim::new(0, 1, -3, 0).unit(), "kg/s^3");
    }
}
