//! The units the models may declare, with their SI base-unit exponents.
//!
//! A variable names its unit by symbol (`Var::unit("N/m")`); the description writes one
//! `UnitDefinitions/Unit` per symbol used, so importers can check connections and convert
//! display units. Symbols follow the spelling common to FMI tools (Modelica's: `.` for a product,
//! `/` for a quotient, a trailing digit for a power: `N.m/rad`, `m/s2`, `kg.m2`).

/// One unit: `value_in_SI = factor * value`, dimension `kg^kg m^m s^s A^a K^k mol^mol cd^cd rad^rad`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unit {
    pub symbol: &'static str,
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub k: i32,
    pub mol: i32,
    pub cd: i32,
    pub rad: i32,
    pub factor: f64,
}

impl Unit {
    /// The exponents in the attribute order of FMI's `BaseUnit` element.
    pub fn exponents(&self) -> [(&'static str, i32); 8] {
        [
            ("kg", self.kg),
            ("m", self.m),
            ("s", self.s),
            ("A", self.a),
            ("K", self.k),
            ("mol", self.mol),
            ("cd", self.cd),
            ("rad", self.rad),
        ]
    }
}

/// Shorthand for the table: exponents of kg, m, s, A, rad (the models use no K, mol, cd).
const fn u(symbol: &'static str, kg: i32, m: i32, s: i32, a: i32, rad: i32, factor: f64) -> Unit {
    Unit {
        symbol,
        kg,
        m,
        s,
        a,
        k: 0,
        mol: 0,
        cd: 0,
        rad,
        factor,
    }
}

/// Every unit a model may use.
pub const UNITS: &[Unit] = &[
    // dimensionless
    u("1", 0, 0, 0, 0, 0, 1.0),
    // mechanics, translational
    u("kg", 1, 0, 0, 0, 0, 1.0),
    u("m", 0, 1, 0, 0, 0, 1.0),
    u("mm", 0, 1, 0, 0, 0, 1e-3),
    u("s", 0, 0, 1, 0, 0, 1.0),
    u("ms", 0, 0, 1, 0, 0, 1e-3),
    u("m/s", 0, 1, -1, 0, 0, 1.0),
    u("m/s2", 0, 1, -2, 0, 0, 1.0),
    u("N", 1, 1, -2, 0, 0, 1.0),
    u("N/m", 1, 0, -2, 0, 0, 1.0),
    u("N.s/m", 1, 0, -1, 0, 0, 1.0),
    u("kg/s", 1, 0, -1, 0, 0, 1.0),
    u("N.s", 1, 1, -1, 0, 0, 1.0),
    // mechanics, rotational (the radian is kept as a base unit, as FMI allows)
    u("rad", 0, 0, 0, 0, 1, 1.0),
    u("deg", 0, 0, 0, 0, 1, std::f64::consts::PI / 180.0),
    u("rad/s", 0, 0, -1, 0, 1, 1.0),
    u("rad/s2", 0, 0, -2, 0, 1, 1.0),
    u("N.m", 1, 2, -2, 0, 0, 1.0),
    u("N.m/rad", 1, 2, -2, 0, -1, 1.0),
    u("N.m/s", 1, 2, -3, 0, 0, 1.0),
    u("N.m.s/rad", 1, 2, -1, 0, -1, 1.0),
    u("kg.m2", 1, 2, 0, 0, 0, 1.0),
    u("N.m.s", 1, 2, -1, 0, 0, 1.0),
    // energy, power, frequency
    u("J", 1, 2, -2, 0, 0, 1.0),
    u("W", 1, 2, -3, 0, 0, 1.0),
    u("1/s", 0, 0, -1, 0, 0, 1.0),
    u("1/s2", 0, 0, -2, 0, 0, 1.0),
    u("Hz", 0, 0, -1, 0, 0, 1.0),
    // electrical (motor models)
    u("A", 0, 0, 0, 1, 0, 1.0),
    u("V", 1, 2, -3, -1, 0, 1.0),
    u("Ohm", 1, 2, -3, -2, 0, 1.0),
    u("H", 1, 2, -2, -2, 0, 1.0),
    u("N.m/A", 1, 2, -2, -1, 0, 1.0),
    u("V.s/rad", 1, 2, -2, -1, -1, 1.0),
];

/// The unit with this symbol, if the table has it.
pub fn lookup(symbol: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|unit| unit.symbol == symbol)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dims(unit: &Unit) -> [i32; 8] {
        unit.exponents().map(|(_, e)| e)
    }

    /// Exponents of a product of two units.
    fn times(a: &Unit, b: &Unit) -> [i32; 8] {
        let (da, db) = (dims(a), dims(b));
        std::array::from_fn(|i| da[i] + db[i])
    }

    fn get(symbol: &str) -> &'static Unit {
        lookup(symbol).unwrap_or_else(|| panic!("unit {symbol} missing"))
    }

    #[test]
    fn required_units_are_present() {
        for symbol in [
            "kg",
            "m",
            "s",
            "m/s",
            "m/s2",
            "N",
            "N/m",
            "N.s/m",
            "rad",
            "rad/s",
            "rad/s2",
            "N.m",
            "N.m/rad",
            "N.m.s/rad",
            "kg.m2",
            "J",
            "W",
            "1/s",
            "1/s2",
            "Hz",
        ] {
            assert!(lookup(symbol).is_some(), "{symbol}");
        }
        assert!(lookup("furlong").is_none());
    }

    #[test]
    fn symbols_are_unique() {
        for (i, a) in UNITS.iter().enumerate() {
            for b in &UNITS[i + 1..] {
                assert_ne!(a.symbol, b.symbol);
            }
        }
    }

    /// The derived units must agree with the physical laws that define them.
    #[test]
    fn exponents_are_consistent() {
        // N = kg m/s2
        assert_eq!(dims(get("N")), times(get("kg"), get("m/s2")));
        // J = N m, W = J/s = N m/s
        assert_eq!(dims(get("J")), times(get("N"), get("m")));
        assert_eq!(dims(get("W")), times(get("N"), get("m/s")));
        // N.m = N m, N.m/rad * rad = N.m, N.m.s/rad * rad/s = N.m
        assert_eq!(dims(get("N.m")), times(get("N"), get("m")));
        assert_eq!(dims(get("N.m")), times(get("N.m/rad"), get("rad")));
        assert_eq!(dims(get("N.m")), times(get("N.m.s/rad"), get("rad/s")));
        // kg.m2 * rad/s2 = N.m rad (torque = inertia * angular acceleration, rad kept)
        let mut torque_rad = dims(get("N.m"));
        torque_rad[7] += 1;
        assert_eq!(times(get("kg.m2"), get("rad/s2")), torque_rad);
        // N/m * m = N, N.s/m * m/s = N
        assert_eq!(dims(get("N")), times(get("N/m"), get("m")));
        assert_eq!(dims(get("N")), times(get("N.s/m"), get("m/s")));
        // Hz = 1/s, 1/s * 1/s = 1/s2
        assert_eq!(dims(get("Hz")), dims(get("1/s")));
        assert_eq!(dims(get("1/s2")), times(get("1/s"), get("1/s")));
        // W = V A, V = Ohm A, N.m/A * A = N.m
        assert_eq!(dims(get("W")), times(get("V"), get("A")));
        assert_eq!(dims(get("V")), times(get("Ohm"), get("A")));
        assert_eq!(dims(get("N.m")), times(get("N.m/A"), get("A")));
        // V.s/rad * rad/s = V
        assert_eq!(dims(get("V")), times(get("V.s/rad"), get("rad/s")));
    }

    #[test]
    fn factors() {
        assert_eq!(get("mm").factor, 0.001);
        assert!((get("deg").factor * 180.0 - std::f64::consts::PI).abs() < 1e-15);
        assert!(
            UNITS
                .iter()
                .filter(|u| !["mm", "ms", "deg"].contains(&u.symbol))
                .all(|u| u.factor == 1.0)
        );
    }
}
