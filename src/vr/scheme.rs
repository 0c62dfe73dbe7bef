//! What a particle's mass and h follow under variable resolution (docs/vr.md §3, §9): the
//! `VariableResolution` parameter (1 Eulerian, 2 Lagrangian) and `-vr:<eulerian|lagrangian>`.

/// The variable-resolution scheme of a run, chosen once when the run is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VrScheme {
    /// `VariableResolution=1`: the talk's scheme. Mass and h follow the map, m_i = c_i m(x_i),
    /// h_i = h(x_i), with the grad-h term and the mass sources S_CE and S_ME (docs/vr.md §3).
    Eulerian,
    /// `VariableResolution=2`: every fluid particle keeps the mass and h it was generated with
    /// (the resolution moves with the fluid). No mass source, no ∇h, total mass exact; for
    /// oscillatory flows, where a band of the Eulerian scheme reflects waves (docs/vr.md §9).
    Lagrangian,
}

impl VrScheme {
    /// The scheme of a `VariableResolution` value (0: none).
    pub fn from_parameter(v: i32) -> Option<VrScheme> {
        match v {
            1 => Some(VrScheme::Eulerian),
            2 => Some(VrScheme::Lagrangian),
            _ => None,
        }
    }

    /// The scheme a `-vr:` value names: `eulerian` or `lagrangian` (any case), or the
    /// parameter's value 1 or 2; None for anything else (`off` included).
    pub fn from_option(v: &str) -> Option<VrScheme> {
        match v.trim().to_ascii_lowercase().as_str() {
            "eulerian" | "1" => Some(VrScheme::Eulerian),
            "lagrangian" | "2" => Some(VrScheme::Lagrangian),
            _ => None,
        }
    }

    /// Its `VariableResolution` value.
    pub fn parameter(self) -> i32 {
        match self {
            VrScheme::Eulerian => 1,
            VrScheme::Lagrangian => 2,
        }
    }

    /// Its name in Run.out and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            VrScheme::Eulerian => "Eulerian",
            VrScheme::Lagrangian => "Lagrangian",
        }
    }

    /// Whether mass and h follow the map along a trajectory (the Eulerian scheme).
    pub fn follows_map(self) -> bool {
        self == VrScheme::Eulerian
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_values_round_trip() {
        for s in [VrScheme::Eulerian, VrScheme::Lagrangian] {
            assert_eq!(VrScheme::from_parameter(s.parameter()), Some(s));
        }
        assert_eq!(VrScheme::from_parameter(0), None);
        for s in [VrScheme::Eulerian, VrScheme::Lagrangian] {
            assert_eq!(VrScheme::from_option(&s.name().to_uppercase()), Some(s));
            assert_eq!(VrScheme::from_option(&s.parameter().to_string()), Some(s));
        }
        assert_eq!(VrScheme::from_option("off"), None);
    }
}
