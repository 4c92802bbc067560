//! Descriptor options shared by `describe`, `match` and `viz distance`, and loading a mesh with
//! its descriptor.

use std::path::Path;
use std::time::{Duration, Instant};

use std::sync::Arc;

use asmw_descriptor::{
    describe_all_with, AngleRange, Descriptor, DescriptorConfig, DescriptorError, DescriptorKind,
    Resources,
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
    /// Memory the descriptor may use: a size (8G, 512M, 2.5GiB, bytes), `auto` (the memory
    /// available when the command starts) or `none`. Fewer operators are solved at once when
    /// the threads would not fit; a mesh whose single eigensolve would not fit is refused, with
    /// the memory it needs, before any eigensolve.
    #[arg(long, default_value = "auto")]
    pub memory_limit: String,
}

/// Parses a size: bytes, or a number with K, M, G or T (powers of 1024; `B`, `iB` accepted).
pub fn parse_size(s: &str) -> Option<usize> {
    let t = s.trim();
    let lower = t.to_ascii_lowercase();
    let digits = lower.trim_end_matches(|c: char| c.is_ascii_alphabetic());
    let unit = &lower[digits.len()..];
    let scale: f64 = match unit {
        "" | "b" => 1.0,
        "k" | "kb" | "kib" => 1024.0,
        "m" | "mb" | "mib" => 1024f64.powi(2),
        "g" | "gb" | "gib" => 1024f64.powi(3),
        "t" | "tb" | "tib" => 1024f64.powi(4),
        _ => return None,
    };
    let x: f64 = digits.trim().parse().ok()?;
    (x.is_finite() && x >= 0.0 && x * scale < usize::MAX as f64).then_some((x * scale) as usize)
}

/// A `Key:  N kB` line of a Linux `/proc` file, in bytes, if present.
fn proc_bytes(file: &str, key: &str) -> Option<usize> {
    let text = std::fs::read_to_string(file).ok()?;
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kib: usize = line[key.len()..].split_whitespace().next()?.parse().ok()?;
    Some(kib * 1024)
}

/// The memory this machine has available now (Linux `MemAvailable`), if known.
fn available_memory() -> Option<usize> {
    proc_bytes("/proc/meminfo", "MemAvailable:")
}

/// This process's peak resident memory in bytes (Linux `VmHWM`), if known.
pub fn peak_memory() -> Option<usize> {
    proc_bytes("/proc/self/status", "VmHWM:")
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

    /// The memory limit these options give (`--memory-limit`).
    pub fn memory_limit(&self) -> Result<Option<usize>, Failure> {
        match self.memory_limit.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(available_memory()),
            "none" => Ok(None),
            other => parse_size(other).map(Some).ok_or_else(|| {
                Failure::input(format!(
                    "--memory-limit {:?}: expected a size (8G, 512M, bytes), auto or none",
                    self.memory_limit
                ))
            }),
        }
    }

    /// The resources of a describe call: the memory limit, and a progress callback if given.
    pub fn resources(
        &self,
        progress: Option<Arc<asmw_descriptor::ProgressFn>>,
    ) -> Result<Resources, Failure> {
        Ok(Resources {
            memory_limit: self.memory_limit()?,
            progress,
            ..Resources::default()
        })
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
pub fn load_and_describe(
    path: &Path,
    cfg: &DescriptorConfig,
    resources: &Resources,
) -> Result<Described, Failure> {
    let t = Instant::now();
    let loaded = crate::load_mesh(path)?;
    let load_time = t.elapsed();
    let descriptor = describe_all_with(&loaded.mesh, std::slice::from_ref(cfg), resources)
        .map_err(|e| describe_failure(path, e))?
        .pop()
        .ok_or_else(|| Failure::numerical(format!("{}: no descriptor", path.display())))?;
    Ok(Described {
        loaded,
        descriptor,
        load_time,
    })
}

/// Configuration and operator faults are bad input; the rest (eigensolver) numerical.
pub fn describe_failure(path: &Path, e: DescriptorError) -> Failure {
    match e {
        DescriptorError::Config(_)
        | DescriptorError::Operator(_)
        | DescriptorError::Wavelet(_)
        | DescriptorError::Memory(_) => Failure::input(format!("{}: {e}", path.display())),
        _ => Failure::numerical(format!("{}: {e}", path.display())),
    }
}

#[cfg(test)]
mod tests {
    use super::parse_size;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("123"), Some(123));
        assert_eq!(parse_size("8G"), Some(8 << 30));
        assert_eq!(parse_size("2.5GiB"), Some(5 << 29));
        assert_eq!(parse_size("512m"), Some(512 << 20));
        assert_eq!(parse_size(" 100 KB "), Some(100 << 10));
        assert_eq!(parse_size("1T"), Some(1 << 40));
        for bad in ["", "G", "-1G", "1X", "nan", "1e400"] {
            assert_eq!(parse_size(bad), None, "{bad:?}");
        }
    }
}
