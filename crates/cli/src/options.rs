//! Descriptor options shared by `describe`, `match` and `viz distance`, and loading a mesh with
//! its descriptor.

use std::path::Path;
use std::time::{Duration, Instant};

use asmw_descriptor::{
    describe, AngleRange, Descriptor, DescriptorConfig, DescriptorError, DescriptorKind,
};
use asmw_mesh::io::LoadedMesh;
use asmw_mesh::RepairReport;

use crate::Failure;

#[derive(clap::Args, Debug, Clone)]
pub struct DescriptorOpts {
    /// asmwd, hks, wks, sgws, ahks, wft, awft or dep.
    #[arg(long, default_value = "asmwd")]
    pub descriptor: String,
    /// Eigenpairs per operator.
    #[arg(long, default_value_t = 200)]
    pub k: usize,
    /// Anisotropy α; several as a comma-separated list (ASMWD stacks one block set per α).
    #[arg(long, default_value = "10")]
    pub alpha: String,
    /// Number of angles L.
    #[arg(long, default_value_t = 8)]
    pub angles: usize,
    /// Wavelet scales J (ASMWD).
    #[arg(long, default_value_t = 5)]
    pub scales: usize,
    /// e_low = λ_max / λ_min of the wavelet scales (default: 100 for ASMWD, 20 for SGWS).
    #[arg(long)]
    pub e_low: Option<f64>,
    /// half: L distinct angles in [0, π); full: the paper's L angles in [0, 2π).
    #[arg(long, default_value = "half")]
    pub angle_range: String,
    /// Use the paper's a_i delta normalisation instead of the intrinsic one.
    #[arg(long)]
    pub area_weighted_delta: bool,
    /// Threads for the distinct operators (0: all).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

impl DescriptorOpts {
    /// The library configuration these options describe.
    pub fn config(&self) -> Result<DescriptorConfig, Failure> {
        let kind = DescriptorKind::parse(&self.descriptor).ok_or_else(|| {
            Failure::input(format!(
                "unknown descriptor {:?} ({})",
                self.descriptor,
                DescriptorKind::names()
            ))
        })?;
        let alphas: Vec<f64> = self
            .alpha
            .split(',')
            .map(|s| s.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| Failure::input(format!("--alpha {:?}: expected numbers", self.alpha)))?;
        let angle_range = AngleRange::parse(&self.angle_range).ok_or_else(|| {
            Failure::input(format!(
                "--angle-range {:?}: expected half or full",
                self.angle_range
            ))
        })?;
        let mut cfg = DescriptorConfig::new(kind);
        cfg.k = self.k;
        cfg.alphas = alphas;
        cfg.angles = self.angles;
        cfg.angle_range = angle_range;
        cfg.scales.count = self.scales;
        if let Some(e) = self.e_low {
            cfg.scales.e_low = e;
        }
        cfg.threads = self.threads;
        if self.area_weighted_delta {
            cfg.delta = asmw_wavelet::DeltaNormalisation::AreaWeighted;
        }
        Ok(cfg)
    }
}

/// A mesh file loaded and described.
pub struct Described {
    pub loaded: LoadedMesh,
    pub descriptor: Descriptor,
    pub load_time: Duration,
}

impl Described {
    /// The mesh vertex of file vertex `v`, or a bad-input failure naming the file.
    pub fn mesh_vertex(&self, path: &Path, v: usize) -> Result<usize, Failure> {
        mesh_vertex(&self.loaded.report, path, v)
    }

    /// The file vertex of mesh vertex `m`.
    pub fn file_vertex(&self, m: usize) -> usize {
        self.loaded.report.original_vertex[m] as usize
    }
}

/// The mesh vertex of file vertex `v` of a loaded file, or a bad-input failure naming the file
/// (removed by repair, or out of range).
pub fn mesh_vertex(report: &RepairReport, path: &Path, v: usize) -> Result<usize, Failure> {
    let map = report.file_to_mesh();
    match map.get(v) {
        Some(Some(m)) => Ok(*m as usize),
        Some(None) => Err(Failure::input(format!(
            "{}: vertex {v} was removed by repair (see asmw info)",
            path.display()
        ))),
        None => Err(Failure::input(format!(
            "{}: vertex {v} out of range: the file has {} vertices (0-based)",
            path.display(),
            map.len()
        ))),
    }
}

/// Loads (with repair) and describes a mesh file.
pub fn load_and_describe(path: &Path, cfg: &DescriptorConfig) -> Result<Described, Failure> {
    let t = Instant::now();
    let loaded = crate::load_mesh(path)?;
    let load_time = t.elapsed();
    let descriptor = describe(&loaded.mesh, cfg).map_err(|e| describe_failure(path, e))?;
    Ok(Described {
        loaded,
        descriptor,
        load_time,
    })
}

/// Configuration and operator faults are bad input; the rest (eigensolver) numerical.
pub fn describe_failure(path: &Path, e: DescriptorError) -> Failure {
    match e {
        DescriptorError::Config(_) | DescriptorError::Operator(_) | DescriptorError::Wavelet(_) => {
            Failure::input(format!("{}: {e}", path.display()))
        }
        _ => Failure::numerical(format!("{}: {e}", path.display())),
    }
}
