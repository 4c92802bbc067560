//! The solver's options: which pairs (`Target`), the threads of one solve (`Threads`), the
//! iterative refinement of its solves (`RefineSolves`) and everything else (`EigsConfig`).

use faer::Par;

/// Which eigenvalues.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// The k smallest, for positive semi-definite `B` (Laplacians). For k ≥ 24 (and
    /// [`EigsConfig::interior_shift`]), shift-invert about an interior σ with about 0.55k
    /// eigenvalues below it, an LDLᵀ whose inertia proves that none of those is missed (σ is
    /// moved into a gap when it lands within a quarter spacing of an eigenvalue); if no
    /// such σ is found or a check fails, and for smaller k, about a σ below 0 scaled to the
    /// problem, `σ = −10⁻⁴ · tr B / tr M` (a far smaller |σ| makes `B − σM` so nearly singular
    /// that rounding in the solves limits the residuals).
    Smallest,
    /// The k nearest σ (shift-invert about σ; an LDLᵀ if σ may be inside the spectrum).
    Nearest(f64),
}

/// How many threads faer and rayon may use for one solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Threads {
    /// One thread (the plan when solving several problems in parallel, one per thread).
    Sequential,
    /// rayon's global pool with this many threads (0: all).
    Rayon(usize),
}

impl Threads {
    pub(crate) fn par(self) -> Par {
        match self {
            Threads::Sequential => Par::Seq,
            Threads::Rayon(1) => Par::Seq,
            Threads::Rayon(t) => Par::rayon(t),
        }
    }
}

/// Whether the Lanczos iteration's shift-invert solves get one step of iterative refinement
/// (`x ← x + (B − σM)⁻¹ (b − (B − σM) x)`: one more solve and one product with B and M each).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefineSolves {
    /// When the backward error measured on the start block's solves exceeds the tolerance:
    /// the unpivoted LDLᵀ of an interior shift loses accuracy on large meshes (measured at
    /// K = 200 on FAUST_r tr_reg_000: 2e-15 at 5K and 20K vertices, 4e-14 at 80K), and what
    /// the solves lose the eigenvectors keep.
    Auto,
    /// Every solve after the start block.
    Always,
    /// None.
    Never,
}

/// Options of a solve.
#[derive(Debug, Clone, PartialEq)]
pub struct EigsConfig {
    /// Number of eigenpairs.
    pub k: usize,
    /// Which ones.
    pub target: Target,
    /// Convergence: Ritz residual ≤ `tol` × |μ| in the shift-inverted problem.
    pub tol: f64,
    /// Most thick restarts before giving up with [`EigsError::NotConverged`].
    pub max_restarts: usize,
    /// Vectors per Lanczos block (solves per block; GEMM width of the reorthogonalisation).
    pub block_size: usize,
    /// Krylov basis size; `None`: `max(3k/2, k + 4·block)` (measured at K = 200: 300 columns are
    /// as fast as 400 at 5K–80K vertices, with locking keeping the extra restarts cheap).
    pub basis_size: Option<usize>,
    /// Seed of the random start block.
    pub seed: u64,
    /// Threads.
    pub threads: Threads,
    /// Problems of at most this dimension are solved densely.
    pub dense_below: usize,
    /// Spectrum slices for [`Target::Smallest`]: the wanted range is cut into this many
    /// intervals, each solved by shift-invert about its own centre (LDLᵀ), so that every Krylov
    /// basis stays small. `None` or `Some(1)`: one slice — measured faster for K = 200 at 5K
    /// and 20K vertices (interior slices need more solves per wanted pair than they save in
    /// reorthogonalisation), so slicing is opt-in.
    pub slices: Option<usize>,
    /// For [`Target::Smallest`] with k ≥ 24: shift-invert about an interior σ near λ_{k/2},
    /// found from the inertia of `B − σM` and checked against it (see [`Target::Smallest`];
    /// measured at K = 200: 442 solves, 16 of them the probe that keeps σ off an eigenvalue,
    /// against 642); `false` keeps the shift below the spectrum.
    pub interior_shift: bool,
    /// For [`Target::Smallest`]: after convergence, Rayleigh–Ritz steps of the pencil (B, M)
    /// itself on `(B − σ₀M)⁻¹ M Φ`, with a Cholesky below the spectrum (per step k more solves
    /// and three n × k × k products, one more factorisation in all). Each step is kept only
    /// when it lowers the largest residual, and repeated (at most 3) while the largest still
    /// exceeds 8× the median and the step at least halved it. It damps what the shift-inverted
    /// convergence test leaves in `‖Bφ − λMφ‖` (mostly modes far above the wanted range).
    /// Pairs still above 6× the median (and above 1e-15 relative) are then repaired: a
    /// Rayleigh–Ritz step on `[Φ, W]`, `W` their image under an LDLᵀ at their mean eigenvalue
    /// (refined solves) outside span Φ, which removes the modes just above them that a step
    /// from below the spectrum barely damps (kept only if it lowers the largest residual).
    /// Measured at K = 200 on FAUST_r and its subdivisions (cotangent Laplacian, largest
    /// relative residual): at tol 1e-12, 5.2e-14 → 7.4e-15 at 5K; with tol 1e-14 see
    /// [`EigsConfig::accurate`]. Off by default.
    pub polish: bool,
    /// Iterative refinement of the Lanczos solves ([`RefineSolves::Auto`] by default).
    pub refine: RefineSolves,
}

impl Default for EigsConfig {
    fn default() -> Self {
        EigsConfig {
            k: 200,
            target: Target::Smallest,
            tol: 1e-12,
            max_restarts: 200,
            block_size: 6,
            basis_size: None,
            seed: 0x5EED,
            threads: Threads::Sequential,
            dense_below: 64,
            slices: None,
            interior_shift: true,
            polish: false,
            refine: RefineSolves::Auto,
        }
    }
}

impl EigsConfig {
    /// An estimate from above of the bytes one solve of an `n × n` problem holds at its peak,
    /// given the length of its factor (`SymbolicShiftInvert::factor_len`, known from the
    /// symbolic analysis before any numeric factorisation). The phases of a solve do not hold
    /// their vectors at once, so the dense part is the largest phase's, in n-vectors:
    /// - the Lanczos iteration: the Krylov basis (m + 2p) with the block's images and products
    ///   (4p), beside k vectors that may still be alive from before it (a failed interior
    ///   attempt, whose fallback runs below the spectrum; the slices solved so far);
    /// - what follows it: the Ritz vectors and their sorted copy (2k); the polish's image of Φ and
    ///   its adoption (2k); the repair's images (3 per repaired pair, at most 16 pairs) beside Φ,
    ///   then its sorted copy;
    /// - with slices, their vectors, the concatenation and its mass image (3k).
    ///
    /// Then two factors (an interior shift's probe, the polish or the repair hold one while
    /// another exists) with their index arrays. Until 2026-12-17 the phases were added up, 1.6×
    /// the measured peak at 80K vertices (K = 200).
    ///
    /// ```
    /// let cfg = asmw_eigs::EigsConfig::default();
    /// // 1M unknowns, K = 200: the dense part dominates (about 4.9 GB here).
    /// let bytes = cfg.memory_estimate(1_000_000, 20_000_000);
    /// assert!(bytes > 8 * 1_000_000 * (300 + 200));
    /// ```
    pub fn memory_estimate(&self, n: usize, factor_len: usize) -> usize {
        let k = self.k.min(n);
        let p = self.block_size.max(1).min(k.max(1));
        let m = self
            .basis_size
            .unwrap_or((3 * k / 2).max(k + 4 * p))
            .max(k + p);
        let lanczos = m + 2 * p + 4 * p + k;
        let after = 2 * k + if self.polish { 3 * 16 } else { 0 };
        let sliced = if self.slices.unwrap_or(1) > 1 {
            3 * k
        } else {
            0
        };
        let columns = lanczos.max(after).max(sliced);
        // Values (8 bytes) and row indices (8) of two factors.
        8 * n * columns + 2 * 16 * factor_len
    }

    /// Residuals at the rounding floor, as scipy's `eigsh` (tol = 0) gives them: tolerance
    /// 1e-14 and [`EigsConfig::polish`], with the defaults otherwise. Measured at K = 200 on
    /// FAUST_r tr_reg_000 and its subdivisions (cotangent Laplacian, scipy in the same run):
    /// largest relative residual 1.2e-15 at 5K vertices (scipy 1.4–2.4e-15), 3.8e-16 at 20K
    /// (1.3e-15), 7.0e-16 at 80K (0.8–1.7e-15), at 5.4–5.8×, 3.7× and 3.7–4.0× scipy's speed
    /// (the defaults: 7–8×, with residuals of 5e-14 to 1.3e-13).
    ///
    /// ```
    /// let cfg = asmw_eigs::EigsConfig { k: 50, ..asmw_eigs::EigsConfig::accurate() };
    /// assert!(cfg.polish && cfg.tol <= 1e-14);
    /// ```
    pub fn accurate() -> Self {
        EigsConfig {
            tol: 1e-14,
            polish: true,
            ..EigsConfig::default()
        }
    }
}
