//! `AngleSet`: the L angles of an anisotropic descriptor and the distinct operators they need.

use std::f64::consts::PI;

/// Which range the L angles are spread over.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AngleRange {
    /// L distinct angles `lπ/L` in [0, π) (the default: θ and θ + π are one operator).
    #[default]
    Half,
    /// The paper's L angles `2lπ/L` in [0, 2π): only the distinct ones (mod π) are solved, each
    /// block repeated where its angle recurs.
    Full,
}

impl AngleRange {
    /// Parses `half` or `full`, the names the CLI, the evaluation and the Python package take.
    ///
    /// ```
    /// use asmw_descriptor::AngleRange;
    /// assert_eq!(AngleRange::parse("full"), Some(AngleRange::Full));
    /// assert_eq!(AngleRange::parse("quarter"), None);
    /// ```
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "half" => Some(AngleRange::Half),
            "full" => Some(AngleRange::Full),
            _ => None,
        }
    }
}

/// L angles, each mapped to one of the distinct operators.
#[derive(Debug, Clone, PartialEq)]
pub struct AngleSet {
    /// The angles θ_l as asked for.
    pub angles: Vec<f64>,
    /// For each angle, the index of its distinct operator in `distinct`.
    pub operator_of: Vec<usize>,
    /// The distinct angles, reduced to [0, π).
    pub distinct: Vec<f64>,
}

impl AngleSet {
    /// The set of `count` angles over `range`. Distinctness is decided on integers (angle
    /// numerators in units of π/L), never on rounded floats.
    ///
    /// ```
    /// use asmw_descriptor::{AngleRange, AngleSet};
    /// let full = AngleSet::new(8, AngleRange::Full);
    /// assert_eq!(full.distinct.len(), 4);
    /// assert_eq!(full.operator_of, vec![0, 1, 2, 3, 0, 1, 2, 3]);
    /// assert_eq!(AngleSet::new(8, AngleRange::Half).distinct.len(), 8);
    /// ```
    pub fn new(count: usize, range: AngleRange) -> Self {
        let l = count.max(1);
        // Angle l is (numerator · π / l) with numerator = l (half) or 2l (full); mod l gives the
        // operator (θ mod π).
        let numerators: Vec<usize> = (0..l)
            .map(|i| match range {
                AngleRange::Half => i,
                AngleRange::Full => 2 * i,
            })
            .collect();
        let mut distinct_keys: Vec<usize> = Vec::new();
        let mut operator_of = Vec::with_capacity(l);
        for &num in &numerators {
            let key = num % l;
            let idx = match distinct_keys.iter().position(|&k| k == key) {
                Some(i) => i,
                None => {
                    distinct_keys.push(key);
                    distinct_keys.len() - 1
                }
            };
            operator_of.push(idx);
        }
        AngleSet {
            angles: numerators
                .iter()
                .map(|&n| n as f64 * PI / l as f64)
                .collect(),
            operator_of,
            distinct: distinct_keys
                .iter()
                .map(|&k| k as f64 * PI / l as f64)
                .collect(),
        }
    }
}
