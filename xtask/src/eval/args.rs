//! `cargo xtask eval`'s and `cargo xtask synthetic`'s command lines.

use std::path::PathBuf;

use asmw_eval::synthetic::SyntheticOptions;
use clap::Parser;

/// Evaluates descriptors by nearest-neighbour matching against ground truth (spec §7).
#[derive(Parser, Debug)]
#[command(
    name = "cargo xtask eval",
    after_help = "Examples:\n  cargo xtask eval                                  # synthetic collection, 40 pairs\n  cargo xtask eval --dataset ../shared/datasets/FAUST_r --pairs 300\n  cargo xtask eval --descriptors asmwd,hks --subjects 3 --poses 3 --pairs 10"
)]
pub struct Args {
    /// `synthetic` (the embedded CAESAR-style collection) or a BCICP-layout folder.
    #[arg(long, default_value = "synthetic")]
    pub(super) dataset: String,
    /// Pairs of test_pairs.txt to evaluate (from the top).
    #[arg(long, default_value_t = 40)]
    pub(super) pairs: usize,
    /// Take every N-th pair of test_pairs.txt (a spread over the list instead of its head).
    #[arg(long, default_value_t = 1)]
    pub(super) every: usize,
    /// Descriptors, comma separated: asmwd,hks,wks,sgws,ahks,wft,awft,dep.
    #[arg(
        long,
        default_value = "asmwd,hks,wks,sgws,ahks,wft,awft,dep",
        value_delimiter = ','
    )]
    pub(super) descriptors: Vec<String>,
    /// Output folder.
    #[arg(long, default_value = "results")]
    pub(super) out: PathBuf,
    /// Descriptor cache folder (default OUT/cache).
    #[arg(long)]
    pub(super) cache: Option<PathBuf>,
    /// Compute every descriptor afresh and store nothing.
    #[arg(long)]
    pub(super) no_cache: bool,
    /// Refuse non-manifold and non-orientable meshes instead of splitting and cutting them
    /// (`RepairOptions::strict()`).
    #[arg(long)]
    pub(super) strict: bool,
    /// Match source → target only (default: both directions of every pair).
    #[arg(long)]
    pub(super) one_direction: bool,
    /// Eigenpairs per operator.
    #[arg(long, default_value_t = 200)]
    pub(super) k: usize,
    /// ASMWD only: e_low (default: the descriptor default).
    #[arg(long)]
    pub(super) e_low: Option<f64>,
    /// ASMWD only: anisotropies α, comma separated (one block set each).
    #[arg(long, value_delimiter = ',')]
    pub(super) alpha: Vec<f64>,
    /// ASMWD only: angles L.
    #[arg(long)]
    pub(super) angles: Option<usize>,
    /// ASMWD only: wavelet scales J.
    #[arg(long)]
    pub(super) scales: Option<usize>,
    /// Curvature smoothing rings, the frames' neighbourhood (every descriptor: one set of
    /// frames serves all).
    #[arg(long)]
    pub(super) smoothing_rings: Option<usize>,
    /// ASMWD only: column normalisation, area-rms, l2 or none.
    #[arg(long)]
    pub(super) columns: Option<String>,
    /// ASMWD only: the paper's area-weighted delta normalisation.
    #[arg(long)]
    pub(super) area_weighted_delta: bool,
    /// AWFT's window eigenvalue scale: none (the default) or ratio (λ / (1 + α), the authors'
    /// code; see `EigenvalueScaling`).
    #[arg(long, default_value = "none")]
    pub(super) awft_scaling: String,
    /// Dense-map refinements to evaluate besides the raw nearest-neighbour maps, comma
    /// separated: fmap, zoomout, fmap-zoomout, discrete, best, oriented, both-ways,
    /// bcicp (default: none).
    #[arg(long, value_delimiter = ',')]
    pub(super) refine: Vec<String>,
    /// Descriptors whose maps are refined (default: every evaluated descriptor).
    #[arg(long, value_delimiter = ',')]
    pub(super) refine_descriptors: Vec<String>,
    /// ZoomOut / discrete optimisation: first basis size.
    #[arg(long, default_value_t = 20)]
    pub(super) k_init: usize,
    /// ZoomOut / discrete optimisation: last basis size.
    #[arg(long, default_value_t = 100)]
    pub(super) k_final: usize,
    /// ZoomOut / discrete optimisation: basis functions added per iteration.
    #[arg(long, default_value_t = 5)]
    pub(super) step: usize,
    /// Functional-map fit: basis size.
    #[arg(long, default_value_t = asmw_match::fit::FIT_SIZE)]
    pub(super) k_fit: usize,
    /// `both-ways`: the second opinion's fit size (k × k), fitted the other way when the map
    /// scores as possibly wrong on a near-isometric pair (0: off).
    #[arg(long, default_value_t = asmw_match::SecondFit::default().k)]
    pub(super) second_fit: usize,
    /// `both-ways`: a forward map scoring below this (and not in doubt) is kept without running
    /// the reverse direction (0: both directions on every pair).
    #[arg(long, default_value_t = asmw_match::PipelineOptions::default().trust)]
    pub(super) trust: f64,
    /// `both-ways`: no third opinion (ZoomOut from the nearest-neighbour map, in each
    /// direction) for a map in doubt.
    #[arg(long)]
    pub(super) no_nearest_opinion: bool,
    /// `both-ways`: no fourth opinion (the discrete optimisation) for a map still in doubt.
    #[arg(long)]
    pub(super) no_discrete_opinion: bool,
    /// `both-ways`: no joint choice of a pair's two maps for a map in doubt.
    #[arg(long)]
    pub(super) no_joint_choice: bool,
    /// `both-ways`: a map scoring above this is in doubt (and asks the opinions).
    #[arg(long, default_value_t = asmw_match::PipelineOptions::default().doubt)]
    pub(super) doubt: f64,
    /// The size ZoomOut goes up to for the shapes' symmetry maps (the flip repair's; capped by
    /// --k-final, which it is by default).
    #[arg(long)]
    pub(super) symmetry_k_final: Option<usize>,
    /// Basis functions added per ZoomOut iteration for the symmetry maps (0: --step's).
    #[arg(long, default_value_t = asmw_match::flips::SYMMETRY_STEP)]
    pub(super) symmetry_step: usize,
    /// Functional-map fit: orientation-term weight, relative to the other terms (0: off).
    #[arg(long, default_value_t = asmw_match::pipeline::ORIENTATION_WEIGHT)]
    pub(super) orientation_weight: f64,
    /// Discrete optimisation: descriptor-term weight.
    #[arg(long)]
    pub(super) discrete_descriptor_weight: Option<f64>,
    /// Farthest-point samples per shape for the refinements' intermediate iterations (0: every
    /// vertex).
    #[arg(long, default_value_t = 2000)]
    pub(super) samples: usize,
    /// `bcicp`: BCICP's iterations.
    #[arg(long, default_value_t = asmw_match::BcicpOptions::default().iterations)]
    pub(super) bcicp_iterations: usize,
    /// `bcicp`: a map in doubt whose `both-ways` map scores below this is also refined from
    /// `both-ways`' own two maps (0: never).
    #[arg(long, default_value_t = asmw_match::PipelineOptions::default().bcicp_polish_below)]
    pub(super) bcicp_polish_below: f64,
    #[command(flatten)]
    pub(super) synthetic: SyntheticArgs,
}

/// The synthetic collection's options (`eval` and `synthetic`).
#[derive(clap::Args, Debug)]
pub struct SyntheticArgs {
    /// Synthetic: subjects.
    #[arg(long, default_value_t = 5)]
    pub(super) subjects: usize,
    /// Synthetic: poses per subject.
    #[arg(long, default_value_t = 4)]
    pub(super) poses: usize,
    /// Synthetic: seed.
    #[arg(long, default_value_t = 2019)]
    pub(super) seed: u64,
    /// Synthetic: vertex noise (fraction of the mean edge length).
    #[arg(long, default_value_t = 0.0)]
    pub(super) noise: f64,
    /// Synthetic: Catmull–Clark levels (3: 6530 vertices; 2: 1634).
    #[arg(long, default_value_t = 3)]
    pub(super) levels: u32,
    /// Synthetic: ground-truth landmarks per shape, drawn uniformly (0: every vertex).
    #[arg(long, default_value_t = 1000)]
    pub(super) landmarks: usize,
}

impl SyntheticArgs {
    pub(super) fn options(&self) -> SyntheticOptions {
        SyntheticOptions {
            subjects: self.subjects,
            poses: self.poses,
            seed: self.seed,
            noise: self.noise,
            levels: self.levels,
            landmarks: (self.landmarks > 0).then_some(self.landmarks),
        }
    }
}

/// Writes the synthetic collection in the BCICP layout.
#[derive(Parser, Debug)]
#[command(name = "cargo xtask synthetic")]
pub struct SyntheticCommand {
    /// Output folder.
    #[arg(long, default_value = "synthetic")]
    pub(super) out: PathBuf,
    #[command(flatten)]
    pub(super) synthetic: SyntheticArgs,
}
