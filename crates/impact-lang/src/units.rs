//! Physical dimensions and units: SI base exponents, unit-token parsing, readable display.

use std::fmt;

/// Exponents of the SI base dimensions [m, kg, s, K]. Angles are dimensionless (rad = 1).
#[derive(serde::Serialize, serde::Deserialize, Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Dim(pub [i8; 4]);

const BASE_SYMBOLS: [&str; 4] = ["m", "kg", "s", "K"];

/// Named dimensions, used to describe values to the user ("a stiffness [N/m]").
const NAMED: &[(Dim, &str, &str)] = &[
    (Dim::NONE, "dimensionless number", "1"),
    (Dim::LENGTH, "length", "m"),
    (Dim::MASS, "mass", "kg"),
    (Dim::TIME, "time", "s"),
    (Dim::TEMPERATURE, "temperature", "K"),
    (Dim::AREA, "area", "m^2"),
    (Dim::VOLUME, "volume", "m^3"),
    (Dim::VELOCITY, "velocity", "m/s"),
    (Dim::ACCELERATION, "acceleration", "m/s^2"),
    (Dim::FREQUENCY, "frequency", "Hz"),
    (Dim::FORCE, "force", "N"),
    (Dim::PRESSURE, "pressure", "Pa"),
    (Dim::ENERGY, "energy", "J"),
    (Dim::POWER, "power", "W"),
    (Dim::STIFFNESS, "stiffness", "N/m"),
    (Dim::STIFFNESS_PER_AREA, "stiffness per area", "Pa/m"),
    (Dim::DENSITY, "density", "kg/m^3"),
    (Dim::MOMENTUM, "momentum", "kg m/s"),
    (Dim::VISCOUS_DAMPING, "damping coefficient", "N s/m"),
];

impl Dim {
    pub const NONE: Dim = Dim([0, 0, 0, 0]);
    pub const LENGTH: Dim = Dim([1, 0, 0, 0]);
    pub const MASS: Dim = Dim([0, 1, 0, 0]);
    pub const TIME: Dim = Dim([0, 0, 1, 0]);
    pub const TEMPERATURE: Dim = Dim([0, 0, 0, 1]);
    pub const AREA: Dim = Dim([2, 0, 0, 0]);
    pub const VOLUME: Dim = Dim([3, 0, 0, 0]);
    pub const VELOCITY: Dim = Dim([1, 0, -1, 0]);
    pub const ACCELERATION: Dim = Dim([1, 0, -2, 0]);
    pub const FREQUENCY: Dim = Dim([0, 0, -1, 0]);
    pub const FORCE: Dim = Dim([1, 1, -2, 0]);
    pub const PRESSURE: Dim = Dim([-1, 1, -2, 0]);
    pub const ENERGY: Dim = Dim([2, 1, -2, 0]);
    pub const POWER: Dim = Dim([2, 1, -3, 0]);
    pub const STIFFNESS: Dim = Dim([0, 1, -2, 0]);
    pub const STIFFNESS_PER_AREA: Dim = Dim([-2, 1, -2, 0]);
    pub const DENSITY: Dim = Dim([-3, 1, 0, 0]);
    pub const MOMENTUM: Dim = Dim([1, 1, -1, 0]);
    pub const VISCOUS_DAMPING: Dim = Dim([0, 1, -1, 0]);

    pub fn is_none(self) -> bool {
        self == Dim::NONE
    }
    /// Product of two quantities' dimensions; `None` if an exponent overflows.
    #[allow(clippy::should_implement_trait)] // fallible, unlike `std::ops::Mul`
    pub fn mul(self, o: Dim) -> Option<Dim> {
        let mut r = [0i8; 4];
        for (i, slot) in r.iter_mut().enumerate() {
            *slot = self.0[i].checked_add(o.0[i])?;
        }
        Some(Dim(r))
    }
    #[allow(clippy::should_implement_trait)] // fallible, unlike `std::ops::Div`
    pub fn div(self, o: Dim) -> Option<Dim> {
        self.mul(o.powi(-1)?)
    }
    /// Integer power; `None` on exponent overflow.
    pub fn powi(self, n: i32) -> Option<Dim> {
        let mut r = [0i8; 4];
        for (i, slot) in r.iter_mut().enumerate() {
            let e = i32::from(self.0[i]).checked_mul(n)?;
            *slot = i8::try_from(e).ok()?;
        }
        Some(Dim(r))
    }
    /// Square root: `None` when an exponent is odd (e.g. sqrt of a length).
    pub fn sqrt(self) -> Option<Dim> {
        if self.0.iter().any(|e| e % 2 != 0) {
            return None;
        }
        Some(Dim(self.0.map(|e| e / 2)))
    }
    /// Name and SI unit if this dimension has a common name.
    pub fn named(self) -> Option<(&'static str, &'static str)> {
        NAMED.iter().find(|(d, _, _)| *d == self).map(|(_, n, u)| (*n, *u))
    }
    /// Base-unit formula like `kg·m⁻¹·s⁻²` (`1` when dimensionless).
    pub fn base_formula(self) -> String {
        let mut parts = Vec::new();
        // kg first reads naturally: kg·m⁻¹·s⁻²
        for &i in &[1usize, 0, 2, 3] {
            let e = self.0[i];
            if e == 0 {
                continue;
            }
            if e == 1 {
                parts.push(BASE_SYMBOLS[i].to_string());
            } else {
                parts.push(format!("{}{}", BASE_SYMBOLS[i], superscript(e)));
            }
        }
        if parts.is_empty() { "1".to_string() } else { parts.join("·") }
    }
    /// The SI unit used to print values: a named unit (`N/m`) or the ASCII base formula.
    pub fn unit_symbol(self) -> String {
        if let Some((_, u)) = self.named() {
            return u.to_string();
        }
        let mut parts = Vec::new();
        for &i in &[1usize, 0, 2, 3] {
            let e = self.0[i];
            match e {
                0 => {}
                1 => parts.push(BASE_SYMBOLS[i].to_string()),
                _ => parts.push(format!("{}^{}", BASE_SYMBOLS[i], e)),
            }
        }
        parts.join(" ")
    }
    /// "a stiffness [N/m]" / "a quantity of dimension [kg·m⁻³·s]".
    pub fn describe(self) -> String {
        match self.named() {
            Some((n, _)) if self.is_none() => format!("a {n}"),
            Some((n, u)) => {
                let article = if n.starts_with(['a', 'e', 'i', 'o', 'u']) { "an" } else { "a" };
                let only_base = u.split(['/', ' ', '^']).all(|a| {
                    a.is_empty() || a.chars().all(|c| c.is_ascii_digit() || c == '-') || BASE_SYMBOLS.contains(&a)
                });
                if !only_base && (u.contains('/') || u.contains(' ') || u.contains('^')) {
                    format!("{article} {n} [{u} = {}]", self.base_formula())
                } else {
                    format!("{article} {n} [{u}]")
                }
            }
            None => format!("a quantity of dimension [{}]", self.base_formula()),
        }
    }
}

fn superscript(e: i8) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if e < 0 {
        s.push('⁻');
    }
    for c in e.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

impl fmt::Display for Dim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.named() {
            Some((_, u)) if !self.is_none() => write!(f, "{u}"),
            _ => write!(f, "{}", self.base_formula()),
        }
    }
}

/// A unit: multiply a number by `factor` to get SI, its dimension is `dim`.
/// The factor is kept as `scale * 10^exp10` so that decimal prefixes convert exactly
/// (`2.5 g/cm^3` is 2500 kg/m^3 to the last bit): use [`Unit::apply`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    pub factor: f64,
    pub dim: Dim,
    pub exp10: i32,
    pub scale: f64,
}

impl Unit {
    /// Convert a number in this unit to SI, dividing by powers of ten rather than
    /// multiplying by their inexact reciprocals.
    pub fn apply(&self, v: f64) -> f64 {
        let x = v * self.scale;
        if self.exp10 >= 0 { x * 10f64.powi(self.exp10) } else { x / 10f64.powi(-self.exp10) }
    }
}

/// SI prefixes accepted before prefixable units.
const PREFIXES: &[(&str, i32)] = &[
    ("p", -12),
    ("n", -9),
    ("u", -6),
    ("µ", -6),
    ("μ", -6),
    ("m", -3),
    ("c", -2),
    ("k", 3),
    ("M", 6),
    ("G", 9),
    ("T", 12),
];

/// Units that take a prefix. `g` is the gram, so `kg` is the SI mass unit.
const SI_UNITS: &[(&str, f64, Dim)] = &[
    ("rad", 1.0, Dim::NONE),
    ("Hz", 1.0, Dim::FREQUENCY),
    ("Pa", 1.0, Dim::PRESSURE),
    ("m", 1.0, Dim::LENGTH),
    ("g", 1e-3, Dim::MASS),
    ("s", 1.0, Dim::TIME),
    ("N", 1.0, Dim::FORCE),
    ("J", 1.0, Dim::ENERGY),
    ("W", 1.0, Dim::POWER),
    ("K", 1.0, Dim::TEMPERATURE),
];

/// Units without prefixes.
const PLAIN_UNITS: &[(&str, f64, Dim)] = &[("deg", std::f64::consts::PI / 180.0, Dim::NONE), ("min", 60.0, Dim::TIME)];

/// Table rows for docs and `impact commands`: (symbol, SI factor, dimension, prefixable).
pub fn unit_table() -> Vec<(&'static str, f64, Dim, bool)> {
    SI_UNITS
        .iter()
        .map(|&(s, f, d)| (s, f, d, true))
        .chain(PLAIN_UNITS.iter().map(|&(s, f, d)| (s, f, d, false)))
        .collect()
}

/// (scale, exp10, dim) of one unit name; the gram is 10^-3 kg.
fn unit_name(s: &str) -> Option<(f64, i32, Dim)> {
    let split = |sym: &str, f: f64| if sym == "g" { (1.0, -3) } else { (f, 0) };
    for &(sym, f, d) in PLAIN_UNITS.iter().chain(SI_UNITS) {
        if s == sym {
            let (sc, e) = split(sym, f);
            return Some((sc, e, d));
        }
    }
    for &(p, pe) in PREFIXES {
        if let Some(rest) = s.strip_prefix(p) {
            for &(sym, f, d) in SI_UNITS {
                if rest == sym {
                    let (sc, e) = split(sym, f);
                    return Some((sc, e + pe, d));
                }
            }
        }
    }
    None
}

/// Parse a unit token such as `kg/m^3`, `4.84e8 kPa/m`'s `kPa/m`, `m/s^2`, `N*m`.
/// `a/b*c` reads left to right: (a/b)*c. Returns `None` for an unknown unit.
pub fn parse_unit(text: &str) -> Option<Unit> {
    let mut scale = 1.0f64;
    let mut exp10 = 0i32;
    let mut dim = Dim::NONE;
    let mut divide = false;
    let mut rest = text;
    loop {
        let end = rest.find(['*', '/']).unwrap_or(rest.len());
        let atom = &rest[..end];
        let (name, exp) = match atom.split_once('^') {
            Some((n, e)) => (n, e.parse::<i32>().ok()?),
            None => (atom, 1),
        };
        let (sc, e10, d) = unit_name(name)?;
        let exp = if divide { -exp } else { exp };
        scale *= sc.powi(exp);
        exp10 = exp10.checked_add(e10.checked_mul(exp)?)?;
        dim = dim.mul(d.powi(exp)?)?;
        if end == rest.len() {
            break;
        }
        divide = rest.as_bytes()[end] == b'/';
        rest = &rest[end + 1..];
    }
    if exp10.abs() > 300 {
        return None;
    }
    Some(Unit { factor: scale * 10f64.powi(exp10), dim, exp10, scale })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SI definitions: 1 kPa = 1e3 Pa, so 4.84e8 kPa/m = 4.84e11 Pa/m (exactly in f64 terms of
    /// the product 4.84e8 * 1e3, which is what a script computes).
    #[test]
    fn kpa_per_m() {
        let u = parse_unit("kPa/m").unwrap();
        assert_eq!(u.dim, Dim::STIFFNESS_PER_AREA);
        assert_eq!(u.apply(4.84e8), 4.84e11);
        // Decimal prefixes convert exactly: 2.5 g/cm^3 = 2500 kg/m^3, 150 mm = 0.15 m.
        assert_eq!(parse_unit("g/cm^3").unwrap().apply(2.5), 2500.0);
        assert_eq!(parse_unit("mm").unwrap().apply(150.0), 0.15);
    }

    /// 39 deg = 39 * pi / 180 rad = 0.680678408... (definition of the degree).
    #[test]
    fn degrees() {
        let u = parse_unit("deg").unwrap();
        assert!((u.apply(39.0) - 0.680_678_408_277_788_5).abs() < 1e-15);
        assert!(u.dim.is_none());
    }

    /// Compound units: kg/m^3 is a density, m/s^2 an acceleration, N/m a stiffness = kg s^-2.
    #[test]
    fn compound() {
        assert_eq!(parse_unit("kg/m^3").unwrap().dim, Dim::DENSITY);
        assert_eq!(parse_unit("m/s^2").unwrap().dim, Dim::ACCELERATION);
        assert_eq!(parse_unit("N/m").unwrap().dim, Dim([0, 1, -2, 0]));
        assert_eq!(parse_unit("m^-1").unwrap().dim, Dim([-1, 0, 0, 0]));
        let ms = parse_unit("ms").unwrap();
        assert_eq!((ms.factor, ms.dim), (1e-3, Dim::TIME));
        let mm = parse_unit("mm").unwrap();
        assert_eq!((mm.factor, mm.dim), (1e-3, Dim::LENGTH));
        assert_eq!(parse_unit("min").unwrap().factor, 60.0);
        assert_eq!(parse_unit("kg").unwrap().factor, 1.0);
        assert_eq!(parse_unit("N*m").unwrap().dim, Dim::ENERGY);
        assert_eq!(parse_unit("GPa").unwrap().factor, 1e9);
        assert!(parse_unit("xyz").is_none());
        assert!(parse_unit("kdeg").is_none());
    }

    /// Dimension algebra: force / length = stiffness; sqrt(m^2) = m; sqrt(m) undefined.
    #[test]
    fn algebra() {
        assert_eq!(Dim::FORCE.div(Dim::LENGTH), Some(Dim::STIFFNESS));
        assert_eq!(Dim::AREA.sqrt(), Some(Dim::LENGTH));
        assert_eq!(Dim::LENGTH.sqrt(), None);
        assert_eq!(Dim::LENGTH.powi(3), Some(Dim::VOLUME));
        assert_eq!(Dim([100, 0, 0, 0]).powi(2), None);
        assert_eq!(Dim::STIFFNESS.describe(), "a stiffness [N/m = kg·s⁻²]");
        assert_eq!(Dim::PRESSURE.describe(), "a pressure [Pa]");
        assert_eq!(Dim([1, 1, 1, 0]).describe(), "a quantity of dimension [kg·m·s]");
    }
}
