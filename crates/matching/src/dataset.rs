//! The BCICP dataset layout of ../shared/datasets (FAUST_r, TOSCA_r): `test_pairs.txt`,
//! `<shape>.off`, `corres/<shape>.vts` and `corres/<shape>.sym.vts` (1-based landmark ids).

use std::path::{Path, PathBuf};

use crate::error::MatchError;

/// A pair of shapes to match, source first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pair {
    /// Source shape name.
    pub source: String,
    /// Target shape name.
    pub target: String,
}

/// One collection folder.
#[derive(Debug, Clone)]
pub struct Collection {
    /// The folder.
    pub dir: PathBuf,
    /// Its name (the folder name).
    pub name: String,
    /// The pairs of `test_pairs.txt`, in order.
    pub pairs: Vec<Pair>,
}

fn bad(path: &Path, message: String) -> MatchError {
    MatchError::Dataset {
        path: path.to_path_buf(),
        message,
    }
}

impl Collection {
    /// Reads `dir/test_pairs.txt` (two names a line, tab or space separated).
    pub fn open(dir: impl AsRef<Path>) -> Result<Self, MatchError> {
        let dir = dir.as_ref().to_path_buf();
        let path = dir.join("test_pairs.txt");
        let text = std::fs::read_to_string(&path).map_err(|e| bad(&path, e.to_string()))?;
        let mut pairs = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let mut it = line.split_whitespace();
            match (it.next(), it.next()) {
                (Some(a), Some(b)) => pairs.push(Pair {
                    source: a.into(),
                    target: b.into(),
                }),
                (None, _) => {}
                _ => {
                    return Err(bad(
                        &path,
                        format!("line {}: expected two shape names", i + 1),
                    ))
                }
            }
        }
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        Ok(Collection { dir, name, pairs })
    }

    /// Path of a shape's mesh.
    pub fn mesh_path(&self, shape: &str) -> PathBuf {
        self.dir.join(format!("{shape}.off"))
    }

    fn read_ids(&self, path: &Path) -> Result<Vec<usize>, MatchError> {
        let text = std::fs::read_to_string(path).map_err(|e| bad(path, e.to_string()))?;
        text.lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(i, l)| {
                let v: usize = l
                    .trim()
                    .parse()
                    .map_err(|_| bad(path, format!("line {}: not a vertex id: {l:?}", i + 1)))?;
                v.checked_sub(1)
                    .ok_or_else(|| bad(path, format!("line {}: ids are 1-based, found 0", i + 1)))
            })
            .collect()
    }

    /// The landmark vertices of a shape, 0-based.
    pub fn landmarks(&self, shape: &str) -> Result<Vec<usize>, MatchError> {
        self.read_ids(&self.dir.join("corres").join(format!("{shape}.vts")))
    }

    /// The symmetric counterparts of the landmarks, 0-based, if the collection has them.
    pub fn symmetric_landmarks(&self, shape: &str) -> Result<Option<Vec<usize>>, MatchError> {
        let p = self.dir.join("corres").join(format!("{shape}.sym.vts"));
        if p.is_file() {
            self.read_ids(&p).map(Some)
        } else {
            Ok(None)
        }
    }
}
