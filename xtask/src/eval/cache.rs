//! The on-disk descriptor cache: one file per (mesh file contents, descriptor configuration),
//! so a rerun or a run with one more descriptor recomputes nothing it already has.

use std::path::{Path, PathBuf};

use asmw_descriptor::DescriptorConfig;
use faer::Mat;

const MAGIC: &[u8; 8] = b"ASMWDC01";

/// FNV-1a, 64 bits: stable across Rust versions and machines (std's hasher is not).
fn fnv1a(bytes: &[u8], mut h: u64) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The cache key of a descriptor of a mesh file: its bytes and every option that changes the
/// values (not the thread count).
pub fn key(mesh_bytes: &[u8], cfg: &DescriptorConfig) -> String {
    let cfg = DescriptorConfig {
        threads: 0,
        ..cfg.clone()
    };
    let h = fnv1a(mesh_bytes, 0xcbf2_9ce4_8422_2325);
    let h = fnv1a(format!("{cfg:?}").as_bytes(), h);
    format!("{}-{h:016x}", cfg.kind.name())
}

/// A cached descriptor: values and the seconds it took to compute.
pub struct Entry {
    pub values: Mat<f64>,
    pub seconds: f64,
}

pub struct Cache {
    dir: Option<PathBuf>,
}

impl Cache {
    /// A cache in `dir`, or none (every lookup misses, nothing is stored).
    pub fn new(dir: Option<PathBuf>) -> Cache {
        Cache { dir }
    }

    fn path(&self, key: &str) -> Option<PathBuf> {
        self.dir.as_ref().map(|d| d.join(format!("{key}.bin")))
    }

    /// The entry for `key`, if present and whole (a truncated or foreign file is a miss).
    pub fn get(&self, key: &str, rows: usize) -> Option<Entry> {
        let bytes = std::fs::read(self.path(key)?).ok()?;
        read(&bytes, rows)
    }

    /// Stores an entry (failures only warn: the cache is an optimisation).
    pub fn put(&self, key: &str, e: &Entry) {
        let Some(path) = self.path(key) else { return };
        let mut out = Vec::with_capacity(32 + 8 * e.values.nrows() * e.values.ncols());
        out.extend(MAGIC);
        out.extend((e.values.nrows() as u64).to_le_bytes());
        out.extend((e.values.ncols() as u64).to_le_bytes());
        out.extend(e.seconds.to_le_bytes());
        for c in 0..e.values.ncols() {
            for r in 0..e.values.nrows() {
                out.extend(e.values[(r, c)].to_le_bytes());
            }
        }
        let tmp = path.with_extension("tmp");
        let stored = path
            .parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|_| std::fs::write(&tmp, &out))
            .and_then(|_| std::fs::rename(&tmp, &path));
        if let Err(err) = stored {
            eprintln!("eval: cannot cache {}: {err}", path.display());
        }
    }
}

fn read(bytes: &[u8], rows: usize) -> Option<Entry> {
    let word = |i: usize| -> Option<[u8; 8]> { bytes.get(8 * i..8 * i + 8)?.try_into().ok() };
    if word(0)? != *MAGIC || u64::from_le_bytes(word(1)?) != rows as u64 {
        return None;
    }
    let cols = usize::try_from(u64::from_le_bytes(word(2)?)).ok()?;
    if bytes.len() != 32 + 8 * rows.checked_mul(cols)? {
        return None;
    }
    let seconds = f64::from_le_bytes(word(3)?);
    let values = Mat::from_fn(rows, cols, |r, c| {
        f64::from_le_bytes(
            bytes[32 + 8 * (c * rows + r)..][..8]
                .try_into()
                .unwrap_or([0; 8]),
        )
    });
    Some(Entry { values, seconds })
}

/// The default cache folder of an output folder.
pub fn default_dir(out: &Path) -> PathBuf {
    out.join("cache")
}

#[cfg(test)]
mod tests {
    use super::*;
    use asmw_descriptor::DescriptorKind;

    #[test]
    fn entries_round_trip_and_keys_follow_contents_and_options() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::new(Some(dir.path().to_path_buf()));
        let cfg = DescriptorConfig::new(DescriptorKind::Hks);
        let k = key(b"OFF 1 2 3", &cfg);
        assert!(cache.get(&k, 3).is_none());
        let values = Mat::from_fn(3, 2, |r, c| (r * 10 + c) as f64 + 0.5);
        cache.put(
            &k,
            &Entry {
                values: values.clone(),
                seconds: 1.5,
            },
        );
        let e = cache.get(&k, 3).unwrap();
        assert_eq!(e.values, values);
        assert_eq!(e.seconds, 1.5);
        assert!(cache.get(&k, 4).is_none(), "row count is checked");
        assert_ne!(k, key(b"OFF 1 2 4", &cfg));
        assert_ne!(
            k,
            key(
                b"OFF 1 2 3",
                &DescriptorConfig {
                    k: 100,
                    ..cfg.clone()
                }
            )
        );
        assert_eq!(
            k,
            key(
                b"OFF 1 2 3",
                &DescriptorConfig {
                    threads: 7,
                    ..cfg.clone()
                }
            )
        );
        // A truncated file is a miss, not a panic.
        let path = dir.path().join(format!("{k}.bin"));
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
        assert!(cache.get(&k, 3).is_none());
        assert!(Cache::new(None).get(&k, 3).is_none());
    }
}
