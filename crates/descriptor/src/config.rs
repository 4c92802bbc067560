//! `DescriptorConfig`: every choice of spec §6, exposed.

use asmw_mesh::{CurvatureOptions, VertexAreas};
use asmw_wavelet::{DeltaNormalisation, ScaleSet};

use crate::angles::AngleRange;
use crate::dep::DepOptions;
use crate::normalise::ColumnNormalisation;
use crate::wft::{AwftOptions, WftOptions};

/// Which descriptor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DescriptorKind {
    /// Anisotropic spectral manifold wavelet descriptor: per α and angle, the scaling and J
    /// wavelet coefficients of the delta at each vertex (L·(J+1) values per α).
    Asmwd,
    /// Heat kernel signature on the isotropic basis, `dimensions` times.
    Hks,
    /// Wave kernel signature on the isotropic basis, `dimensions` energies.
    Wks,
    /// Isotropic spectral graph wavelet signature: `dimensions − 1` scales + scaling function.
    Sgws,
    /// Anisotropic HKS: HKS on each angle's ALBO basis, `dimensions / angles` times each.
    Ahks,
    /// Spectral windowed Fourier transform (Boscaini et al. 2015): the windowed power of
    /// [`WftOptions::functions`] at [`WftOptions::taus`] on the isotropic basis.
    Wft,
    /// Anisotropic WFT (Melzi et al. 2016): the same on the ALBO bases of
    /// [`AwftOptions::alphas`] × [`AwftOptions::angles`], isotropic input functions.
    Awft,
    /// Discrete time evolution process (Melzi et al. 2018): paths of every length under a
    /// thresholded biharmonic affinity, one column per [`DepOptions::deltas`]. O(n²).
    Dep,
}

impl DescriptorKind {
    /// Every kind, ASMWD first (the order of the evaluation's tables).
    pub const ALL: [DescriptorKind; 8] = [
        DescriptorKind::Asmwd,
        DescriptorKind::Hks,
        DescriptorKind::Wks,
        DescriptorKind::Sgws,
        DescriptorKind::Ahks,
        DescriptorKind::Wft,
        DescriptorKind::Awft,
        DescriptorKind::Dep,
    ];

    /// The lower-case names `parse` accepts, comma-separated (for messages and help).
    ///
    /// ```
    /// assert_eq!(asmw_descriptor::DescriptorKind::names(), "asmwd, hks, wks, sgws, ahks, wft, awft, dep");
    /// ```
    pub fn names() -> String {
        Self::ALL.map(|k| k.name().to_ascii_lowercase()).join(", ")
    }

    /// Whether the descriptor is built on the anisotropic (ALBO) bases: ASMWD, AHKS and AWFT.
    ///
    /// ```
    /// use asmw_descriptor::DescriptorKind;
    /// let aniso: Vec<_> = DescriptorKind::ALL.into_iter().filter(|k| k.is_anisotropic()).collect();
    /// assert_eq!(aniso, [DescriptorKind::Asmwd, DescriptorKind::Ahks, DescriptorKind::Awft]);
    /// ```
    pub fn is_anisotropic(self) -> bool {
        matches!(
            self,
            DescriptorKind::Asmwd | DescriptorKind::Ahks | DescriptorKind::Awft
        )
    }

    /// Upper-case name (`"ASMWD"`, `"HKS"`, …).
    pub fn name(self) -> &'static str {
        match self {
            DescriptorKind::Asmwd => "ASMWD",
            DescriptorKind::Hks => "HKS",
            DescriptorKind::Wks => "WKS",
            DescriptorKind::Sgws => "SGWS",
            DescriptorKind::Ahks => "AHKS",
            DescriptorKind::Wft => "WFT",
            DescriptorKind::Awft => "AWFT",
            DescriptorKind::Dep => "DEP",
        }
    }

    /// Parses `asmwd|hks|wks|sgws|ahks|wft|awft|dep` (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s.to_ascii_lowercase().as_str() {
            "asmwd" => DescriptorKind::Asmwd,
            "hks" => DescriptorKind::Hks,
            "wks" => DescriptorKind::Wks,
            "sgws" => DescriptorKind::Sgws,
            "ahks" => DescriptorKind::Ahks,
            "wft" => DescriptorKind::Wft,
            "awft" => DescriptorKind::Awft,
            "dep" => DescriptorKind::Dep,
            _ => return None,
        })
    }
}

/// Options of [`describe`](crate::describe). Defaults are the paper's settings with the spec's
/// fixes: K = 200, α = 10, L = 8 distinct angles in [0, π), J = 5, intrinsic delta
/// normalisation, area-weighted RMS column scaling, 48 dimensions for the baselines; e_low = 100
/// for ASMWD and 20 (SGWT's default) for SGWS.
///
/// e_low and the delta normalisation were chosen by measurement (`cargo xtask eval`, mean
/// geodesic error of ASMWD): FAUST_r first 10 pairs — e_low 20: 0.141, 100: 0.133, 400: 0.153;
/// α 3: 0.134, 10: 0.133, 30: 0.161 (e_low 100); the paper's area-weighted delta 0.196 against
/// 0.141 intrinsic (e_low 20). TOSCA_r_iso first 6 pairs — e_low 20: 0.154, 100: 0.134.
#[derive(Debug, Clone, PartialEq)]
pub struct DescriptorConfig {
    /// Which descriptor.
    pub kind: DescriptorKind,
    /// Eigenpairs per operator.
    pub k: usize,
    /// Anisotropies (ASMWD: one block set per α; AHKS uses the first).
    pub alphas: Vec<f64>,
    /// Number of angles L.
    pub angles: usize,
    /// Range of the angles.
    pub angle_range: AngleRange,
    /// Wavelet scales (ASMWD).
    pub scales: ScaleSet,
    /// Delta normalisation (ASMWD, SGWS).
    pub delta: DeltaNormalisation,
    /// Column scaling.
    pub columns: ColumnNormalisation,
    /// Dimensions of HKS, WKS, SGWS and AHKS.
    pub dimensions: usize,
    /// Curvature estimate for the frames.
    pub curvature: CurvatureOptions,
    /// Vertex areas (mass).
    pub vertex_areas: VertexAreas,
    /// Eigensolver tolerance.
    pub tol: f64,
    /// Threads for the distinct operators (0: all available).
    pub threads: usize,
    /// WFT's windows and functions.
    pub wft: WftOptions,
    /// AWFT's windows, operators and functions.
    pub awft: AwftOptions,
    /// DEP's scales, contraction and memory budget.
    pub dep: DepOptions,
}

impl DescriptorConfig {
    /// The distinct ALBO operators `(α, θ)` this configuration solves, in solving order (θ and
    /// θ + π are one operator; HKS, WKS and SGWS use the isotropic one).
    ///
    /// ```
    /// use asmw_descriptor::{AngleRange, DescriptorConfig, DescriptorKind};
    /// let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
    /// assert_eq!(cfg.operators().len(), 8);
    /// let paper = DescriptorConfig { angle_range: AngleRange::Full, ..cfg };
    /// assert_eq!(paper.operators().len(), 4);
    /// assert_eq!(DescriptorConfig::new(DescriptorKind::Hks).operators(), vec![(0.0, 0.0)]);
    /// ```
    pub fn operators(&self) -> Vec<(f64, f64)> {
        crate::describe::operators(self, &crate::AngleSet::new(self.angles, self.angle_range))
    }

    /// The eigensolver options of this configuration's solves: its `k` smallest pairs at its
    /// tolerance, one thread per solve (the distinct operators run in parallel instead).
    pub fn eigs_config(&self) -> asmw_eigs::EigsConfig {
        asmw_eigs::EigsConfig {
            k: self.k,
            target: asmw_eigs::Target::Smallest,
            tol: self.tol,
            threads: asmw_eigs::Threads::Sequential,
            ..Default::default()
        }
    }

    /// The defaults for `kind`.
    pub fn new(kind: DescriptorKind) -> Self {
        DescriptorConfig {
            kind,
            k: 200,
            alphas: vec![10.0],
            angles: 8,
            angle_range: AngleRange::Half,
            scales: ScaleSet {
                e_low: if kind == DescriptorKind::Asmwd {
                    100.0
                } else {
                    20.0
                },
                ..ScaleSet::default()
            },
            delta: DeltaNormalisation::Intrinsic,
            columns: ColumnNormalisation::AreaRms,
            dimensions: 48,
            curvature: CurvatureOptions::default(),
            vertex_areas: VertexAreas::MixedVoronoi,
            tol: 1e-10,
            threads: 0,
            wft: WftOptions::default(),
            awft: AwftOptions::default(),
            dep: DepOptions::default(),
        }
    }
}
