//! The 18 control units of the thesis (§2.3.4, Fig. 2.8), in the thesis's order.
/// Number of control units.
pub const N_UNITS: usize = 18;

/// Names of the control units, in the order of every activation vector.
pub const UNIT_NAMES: [&str; N_UNITS] = [
    "GGa", "GGm", "GGp", "HG", "SG", "SLa", "SLp", "IL", "Va", "Vm", "Vp", "Ta", "Tm", "Tp", "GH",
    "MH", "JO", "JC",
];

/// The extrinsic set of thesis Fig. 5.4 (plus the jaw groups).
pub const EXTRINSIC: [&str; 9] = ["GGa", "GGm", "GGp", "HG", "SG", "GH", "MH", "JO", "JC"];

/// Index of a unit by name (case-sensitive, as the thesis writes them).
pub fn unit_index(name: &str) -> Option<usize> {
    UNIT_NAMES.iter().position(|n| *n == name)
}

/// Parse `GGp=0.2,SG=0.1` into an activation vector; names and ranges are checked.
pub fn parse_activations(spec: &str) -> Result<[f64; N_UNITS], String> {
    let mut a = [0.0; N_UNITS];
    for part in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let (name, val) = part
            .split_once('=')
            .ok_or_else(|| format!("activation '{part}': expected UNIT=VALUE, e.g. GGp=0.2"))?;
        let name = name.trim();
        let i = unit_index(name).ok_or_else(|| {
            format!(
                "unknown muscle unit '{name}' (units: {})",
                UNIT_NAMES.join(" ")
            )
        })?;
        let v: f64 = val
            .trim()
            .parse()
            .map_err(|_| format!("activation of {name}: '{}' is not a number", val.trim()))?;
        if !v.is_finite() || !(0.0..=1.0).contains(&v) {
            return Err(format!(
                "activation of {name} = {} is outside [0, 1]",
                val.trim()
            ));
        }
        a[i] = v;
    }
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn parses_and_rejects() {
        let a = parse_activations("GGp=0.2, SG=0.1").unwrap();
        assert_eq!(a[2], 0.2);
        assert_eq!(a[4], 0.1);
        assert!(parse_activations("XX=0.1")
            .unwrap_err()
            .contains("unknown muscle unit 'XX'"));
        assert!(parse_activations("GGa=1.5")
            .unwrap_err()
            .contains("outside [0, 1]"));
        assert!(parse_activations("GGa=NaN")
            .unwrap_err()
            .contains("outside"));
        assert!(parse_activations("GGa").unwrap_err().contains("UNIT=VALUE"));
    }
}
